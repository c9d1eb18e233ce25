//! A video of some envs (`pronk play --video`, `pronk eval --video`): one
//! tile per env, each with a camera that follows its robot, rendered off
//! screen (see [`super::scene_render`]) at a fixed frame rate of
//! simulation time.

use std::path::Path;

use glam::Vec3;

use super::scene_mesh::{self, Camera};
use super::scene_render::SceneRenderer;
use super::video_file::VideoFile;
use crate::model::RobotModel;
use crate::physics::kinematics::Kinematics;
use crate::physics::BatchState;
use crate::terrain::Heightfield;

/// Pixels of one env's tile, [width, height].
pub const TILE: [u32; 2] = [320, 240];
/// Most envs one video shows.
pub const MAX_TILES: usize = 16;

/// A video being recorded.
pub struct VideoRecording {
    renderer: SceneRenderer,
    file: VideoFile,
    model: RobotModel,
    kin: Kinematics,
    envs: Vec<usize>,
    /// Camera distance (m), fixed at the first frame from the robot's size.
    distance: Option<f32>,
    frame_ns: f64,
    /// When the next frame falls due (ns); `None` before the first state.
    next_ns: Option<f64>,
}

impl VideoRecording {
    /// Start a video of envs `envs` of `model` on `terrain` at `path`
    /// (which must not exist; see [`VideoFile`] for the formats), `fps`
    /// frames per second of simulation time.
    pub fn create(
        path: &Path,
        model: &RobotModel,
        terrain: &Heightfield,
        envs: Vec<usize>,
        fps: u32,
    ) -> Result<Self, String> {
        if envs.is_empty() || envs.len() > MAX_TILES {
            return Err(format!(
                "--video shows 1 to {MAX_TILES} envs, not {} (choose them with --record-envs)",
                envs.len()
            ));
        }
        if !(1..=1000).contains(&fps) {
            return Err(format!(
                "--video-fps: {fps} is not 1 to 1000 frames per second"
            ));
        }
        crate::json_file::check_target(path)?;
        let renderer = SceneRenderer::new(TILE, envs.len(), &scene_mesh::terrain(terrain))?;
        let [w, h] = renderer.size();
        let file = VideoFile::create(path, w, h, fps)?;
        Ok(Self {
            renderer,
            file,
            model: model.clone(),
            kin: Kinematics::new(model),
            envs,
            distance: None,
            frame_ns: 1e9 / fps as f64,
            next_ns: None,
        })
    }

    /// The adapter that renders, by name.
    pub fn adapter(&self) -> &str {
        &self.renderer.adapter
    }

    /// The state at simulation time `ns` (nanoseconds): rendered where a
    /// frame falls due (the first state given is the first frame).
    pub fn record(&mut self, ns: u64, batch: &BatchState) -> Result<(), String> {
        let due = *self.next_ns.get_or_insert(ns as f64);
        if (ns as f64) < due - 1e3 {
            return Ok(());
        }
        self.next_ns = Some(due + self.frame_ns);
        let aspect = TILE[0] as f32 / TILE[1] as f32;
        let mut views = Vec::with_capacity(self.envs.len());
        for &e in &self.envs {
            self.kin.update(&self.model, &batch.env(e));
            let base: Vec3 = self.kin.pose_world[0].trans.into();
            let distance = *self.distance.get_or_insert_with(|| {
                let reach = (0..self.model.num_bodies())
                    .map(|b| (Vec3::from(self.kin.pose_world[b].trans) - base).length())
                    .fold(0.0f32, f32::max);
                (3.5 * reach).max(1.0)
            });
            let mut mesh = Vec::new();
            scene_mesh::robot(&mut mesh, &self.model, &self.kin);
            views.push((Camera::following(base, distance, aspect), mesh));
        }
        let frame = self.renderer.render(&views)?;
        self.file.push(&frame)
    }

    /// Close the video; returns the number of frames.
    pub fn finish(self) -> Result<usize, String> {
        self.file.finish()
    }
}
