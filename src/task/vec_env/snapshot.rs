//! The env's evolving state as `[N, k]` tensors for checkpoints, and back.

use burn::tensor::Tensor;

use super::pipeline::VecEnv;

/// Entry `[0, 0]` of a snapshot tensor, on the host.
fn first_value(t: Tensor<2>) -> Result<f32, String> {
    let v = t
        .narrow(0, 0, 1)
        .narrow(1, 0, 1)
        .into_data()
        .convert::<f32>()
        .try_to_vec::<f32>();
    Ok(v.map_err(|e| format!("{e:?}"))?[0])
}

impl VecEnv {
    /// Every tensor of the env's evolving state (physics, commands, delayed
    /// actions, observation history, episode buffers) as `[N, k]` tensors, for checkpoints; [`Self::restore`]
    /// puts them back. The episode log is not included: take it first.
    pub fn snapshot(&self) -> Vec<Tensor<2>> {
        let n = self.num_envs;
        let col = |t: &Tensor<1>| t.clone().reshape([n, 1]);
        let c = &self.commands;
        let t = &self.sim.tensors;
        let mut v = vec![
            t.state.clone().transpose(),
            t.env_params.clone().transpose(),
            t.out.clone().transpose(),
            col(&c.lin_vel_x),
            col(&c.lin_vel_y),
            col(&c.ang_vel_yaw),
            col(&c.heading),
            col(&c.time_left),
            col(&self.episode_steps.clone().float()),
            self.actions.clone(),
            self.last_joint_vel.clone(),
            self.feet_air_time.clone(),
            self.last_contacts.clone(),
            col(&self.episode_return),
            Tensor::<2>::full([n, 1], self.step_count as f32, &self.device),
            self.joint_offset.clone(),
            self.stride_time.clone(),
            self.prev_actions.clone(),
        ];
        v.extend(self.delayed.iter().cloned());
        v.extend(self.history.iter().cloned());
        if let Some(l) = &self.levels {
            v.push(col(&l.levels.clone().float()));
            v.push(self.origins.clone());
        }
        if let (Some(g), Some(c)) = (&self.gait, &self.gait_curriculum) {
            v.push(col(&g.slot));
            v.push(col(&g.frequency));
            v.push(Tensor::<2>::full(
                [n, 1],
                c.available().len() as f32,
                &self.device,
            ));
            let scales = Tensor::<1>::from_floats(c.scales(), &self.device);
            v.push(scales.unsqueeze::<2>().repeat_dim(0, n));
        }
        if let Some((_, w)) = &self.command_curriculum {
            v.push(w.clone().unsqueeze());
        }
        v.extend(self.episode_terms.iter().map(col));
        if let Some(g) = &self.reference_gait {
            v.push(g.rho.clone());
            v.push(g.weights_flat());
        }
        v
    }

    /// Restore a [`Self::snapshot`] of an env with the same config.
    pub fn restore(&mut self, mut v: Vec<Tensor<2>>) -> Result<(), String> {
        let want: Vec<[usize; 2]> = self.snapshot().iter().map(|t| t.dims()).collect();
        let got: Vec<[usize; 2]> = v.iter().map(|t| t.dims()).collect();
        if want != got {
            return Err(format!(
                "env snapshot has shapes {got:?}, this env needs {want:?}"
            ));
        }
        if let Some(g) = &mut self.reference_gait {
            let weights = v.pop().expect("length checked");
            let rho = v.pop().expect("length checked");
            g.restore(rho, weights);
        }
        let col = |t: Tensor<2>| t.reshape([self.num_envs]);
        let mut rest = v.split_off(18);
        let mut terms = rest.split_off(self.delayed.len());
        self.delayed = rest.into();
        if self.history.is_some() {
            let tail = terms.split_off(1);
            self.history = terms.pop();
            terms = tail;
        }
        if let Some(l) = &mut self.levels {
            let tail = terms.split_off(2);
            let [levels, origins]: [Tensor<2>; 2] = terms.try_into().expect("length checked");
            l.levels = levels.reshape([self.num_envs]).int();
            self.origins = origins;
            terms = tail;
        }
        if let (Some(g), Some(c)) = (&mut self.gait, &mut self.gait_curriculum) {
            let tail = terms.split_off(4);
            let [slot, freq, unlocked, scales]: [Tensor<2>; 4] =
                terms.try_into().expect("length checked");
            g.restore(col(slot), col(freq));
            let scales = scales
                .narrow(0, 0, 1)
                .into_data()
                .convert::<f32>()
                .try_to_vec::<f32>()
                .map_err(|e| format!("{e:?}"))?;
            c.set_state(first_value(unlocked)? as usize, &scales)?;
            terms = tail;
        }
        if let Some((c, w)) = &mut self.command_curriculum {
            let tail = terms.split_off(1);
            let weights = terms.pop().expect("length checked");
            c.weights = weights
                .clone()
                .into_data()
                .convert::<f32>()
                .try_to_vec::<f32>()
                .map_err(|e| format!("{e:?}"))?;
            *w = weights.reshape([c.weights.len()]);
            terms = tail;
        }
        let mut it = v.into_iter();
        let mut next = || it.next().expect("length checked");
        self.sim.tensors.state = next().transpose();
        self.sim.tensors.env_params = next().transpose();
        self.sim.tensors.out = next().transpose();
        self.commands.lin_vel_x = col(next());
        self.commands.lin_vel_y = col(next());
        self.commands.ang_vel_yaw = col(next());
        self.commands.heading = col(next());
        self.commands.time_left = col(next());
        self.episode_steps = col(next()).int();
        self.actions = next();
        self.last_joint_vel = next();
        self.feet_air_time = next();
        self.last_contacts = next();
        self.episode_return = col(next());
        self.step_count = first_value(next())? as u64;
        self.joint_offset = next();
        self.stride_time = next();
        self.prev_actions = next();
        self.episode_terms = terms.into_iter().map(col).collect();
        Ok(())
    }
}
