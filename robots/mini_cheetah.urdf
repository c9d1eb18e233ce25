<?xml version="1.0"?>
<!--
  MIT Mini Cheetah, authored for pronk from published figures. Primitive shapes only (no meshes).
  Layout and naming follow the pronk convention (the MIT files call these body/abad/hip/knee):
  root link "base" = body; per leg L in FL FR RL RR: L_hip (= MIT ab/ad link), L_thigh (= MIT hip/upper link),
  L_calf (= MIT knee/lower link), L_foot; L_hip_joint (ab/ad, axis +x), L_thigh_joint (hip, axis +y),
  L_calf_joint (knee, axis +y), fixed L_foot_fixed.
  SIGN CONVENTION: MIT's hip and knee joints turn the opposite way (public Mini Cheetah URDFs use axis 0 -1 0,
  rapid-locomotion-rl stands at hip -0.8, knee +1.62). Here the axes are +y like the Unitree files, so
  thigh_here = -hip_MIT and calf_here = -knee_MIT; ab/ad is unchanged. The knee points backwards.

  Sources:
  * Katz, Di Carlo, Kim, "Mini Cheetah: A Platform for Pushing the Limits of Dynamic Quadruped Control",
    ICRA 2019, and Kim et al., "Vision Aided Dynamic Exploration of Unstructured Terrain with a Small-Scale
    Quadruped Robot" ("a 0.3 m tall, 9 kg quadruped"): 9 kg robot, 12 identical actuators with 6:1 gearboxes;
    knee total reduction 9.33:1 (MiniCheetah.h kneeGearRatio).
  * Masses, CoM, inertias, link lengths and offsets: MIT Cheetah-Software common/include/Dynamics/MiniCheetah.h
    (buildMiniCheetah(), "inertia parameters of all bodies are determined from CAD"):
    body 3.3 kg, inertia diag(11253, 36203, 42673)e-6; ab/ad link 0.54 kg, CoM (0, 0.036, 0) left;
    hip link 0.634 kg, CoM (0, 0.016, -0.02); knee link 0.064 kg, CoM (0, 0, -0.061);
    rotors 0.055 kg, inertia diag(33, 33, 63)e-6 about their spin axis;
    ab/ad joints at (+-0.19, +-0.049, 0); hip joint 0.062 outboard of ab/ad; upper link 0.209 m;
    lower link 0.195 m from knee to ground contact point (MiniCheetah.h as carried by current Cheetah-Software
    forks, where the earlier kneeLinkLength 0.175 / maxLegLength 0.384 are commented out in favour of
    0.195 / 0.409; its kneeLinkY_offset 0.004 is used only by the leg kinematics and is not modelled here).
    Right legs mirror the left in y (MIT flipAlongAxis(Y)); MIT does not mirror rear legs in x.
    Rotors (12 x 0.055 kg) are lumped rigidly into the link that carries them, as in MIT's model:
    ab/ad rotor into base at (+-0.125, +-0.049, 0); hip rotor into L_hip at (0, +-0.04, 0); knee rotor
    into L_thigh at its origin (the knee motor is coaxial with the hip). Their reflected inertia is NOT in
    the links (see pd.armature in mini_cheetah.toml: 6^2 x 63e-6 = 0.002268, knee 9.33^2 x 63e-6 = 0.005484).
  * Foot: squash ball (Katz, build-its-inprogress.blogspot.com), sphere radius 0.02 m, centred 0.175 m below
    the knee so its bottom is at MIT's 0.195 m contact length; mass 0.001 kg as in the rapid-locomotion-rl
    (Margolis et al. 2022) resources/robots/mini_cheetah/urdf/mini_cheetah.urdf (read via the fork
    github.com/Ijxuan/rapid-locomotion-rl-train).
  * Position limits: ab/ad +-1.6, hip +-2.6, knee +-2.6 rad (software limits of the rapid-locomotion-rl
    mini_cheetah.urdf; symmetric, so unchanged by the sign flip).
  * Effort: 18 N m ab/ad and hip = motorTauMax 3 N m x 6 (MiniCheetah.h); knee 28 N m = 3 x 9.33
    (rapid-locomotion-rl uses 18/18/26). Velocity: 40 rad/s ab/ad and hip, 25.7 rad/s knee = zero-torque speed
    of the MIT actuator model, V/(2 gr Kt) with V = 24 V, Kt = 0.05 (rapid-locomotion-rl: 40/40/26).
  * Collision: base box 0.38 x 0.098 x 0.10 m = MIT bodyLength/bodyWidth/bodyHeight (the box MIT's simulator
    uses for body contact points). Thigh box 0.030 x 0.015 (rapid-locomotion-rl thigh box).
  Total mass (sum of all links): 8.916 kg (published: 9 kg).
-->
<robot name="mini_cheetah">

  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.52"/>
      <inertia ixx="0.01203322" ixy="0" ixz="0" iyy="0.0397725" iyz="0" izz="0.04677072"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.38 0.098 0.1"/>
      </geometry>
    </collision>
  </link>

  <!-- FL leg -->
  <joint name="FL_hip_joint" type="revolute">
    <origin xyz="0.19 0.049 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="1.6" effort="18" velocity="40"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FL_hip">
    <inertial>
      <origin xyz="0 0.0363697479 0" rpy="0 0 0"/>
      <mass value="0.595"/>
      <inertia ixx="0.0004147986555" ixy="5.8e-05" ixz="4.5e-07" iyy="0.000623" iyz="9.5e-07" izz="0.0004777986555"/>
    </inertial>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin xyz="0 0.062 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="18" velocity="40"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="0 0.01472278665 -0.01840348331" rpy="0 0 0"/>
      <mass value="0.689"/>
      <inertia ixx="0.002049199884" ixy="0.000245" ixz="1.3e-05" iyy="0.002186243832" iyz="1.769506531e-05" izz="0.0004539560522"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1045" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.015 0.209"/>
      </geometry>
    </collision>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.209" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="28" velocity="25.7"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FL_calf">
    <inertial>
      <origin xyz="0 0 -0.061" rpy="0 0 0"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.0775" rpy="0 0 0"/>
      <geometry>
        <box size="0.016 0.016 0.155"/>
      </geometry>
    </collision>
  </link>
  <joint name="FL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.175" rpy="0 0 0"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>
  <link name="FL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
    </collision>
  </link>

  <!-- FR leg -->
  <joint name="FR_hip_joint" type="revolute">
    <origin xyz="0.19 -0.049 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="1.6" effort="18" velocity="40"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FR_hip">
    <inertial>
      <origin xyz="0 -0.0363697479 0" rpy="0 0 0"/>
      <mass value="0.595"/>
      <inertia ixx="0.0004147986555" ixy="-5.8e-05" ixz="4.5e-07" iyy="0.000623" iyz="-9.5e-07" izz="0.0004777986555"/>
    </inertial>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin xyz="0 -0.062 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="18" velocity="40"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="0 -0.01472278665 -0.01840348331" rpy="0 0 0"/>
      <mass value="0.689"/>
      <inertia ixx="0.002049199884" ixy="-0.000245" ixz="1.3e-05" iyy="0.002186243832" iyz="-1.769506531e-05" izz="0.0004539560522"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1045" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.015 0.209"/>
      </geometry>
    </collision>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.209" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="28" velocity="25.7"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FR_calf">
    <inertial>
      <origin xyz="0 0 -0.061" rpy="0 0 0"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.0775" rpy="0 0 0"/>
      <geometry>
        <box size="0.016 0.016 0.155"/>
      </geometry>
    </collision>
  </link>
  <joint name="FR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.175" rpy="0 0 0"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <link name="FR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
    </collision>
  </link>

  <!-- RL leg -->
  <joint name="RL_hip_joint" type="revolute">
    <origin xyz="-0.19 0.049 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="1.6" effort="18" velocity="40"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RL_hip">
    <inertial>
      <origin xyz="0 0.0363697479 0" rpy="0 0 0"/>
      <mass value="0.595"/>
      <inertia ixx="0.0004147986555" ixy="5.8e-05" ixz="4.5e-07" iyy="0.000623" iyz="9.5e-07" izz="0.0004777986555"/>
    </inertial>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin xyz="0 0.062 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="18" velocity="40"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RL_thigh">
    <inertial>
      <origin xyz="0 0.01472278665 -0.01840348331" rpy="0 0 0"/>
      <mass value="0.689"/>
      <inertia ixx="0.002049199884" ixy="0.000245" ixz="1.3e-05" iyy="0.002186243832" iyz="1.769506531e-05" izz="0.0004539560522"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1045" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.015 0.209"/>
      </geometry>
    </collision>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.209" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="28" velocity="25.7"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RL_calf">
    <inertial>
      <origin xyz="0 0 -0.061" rpy="0 0 0"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.0775" rpy="0 0 0"/>
      <geometry>
        <box size="0.016 0.016 0.155"/>
      </geometry>
    </collision>
  </link>
  <joint name="RL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.175" rpy="0 0 0"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
  <link name="RL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
    </collision>
  </link>

  <!-- RR leg -->
  <joint name="RR_hip_joint" type="revolute">
    <origin xyz="-0.19 -0.049 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.6" upper="1.6" effort="18" velocity="40"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RR_hip">
    <inertial>
      <origin xyz="0 -0.0363697479 0" rpy="0 0 0"/>
      <mass value="0.595"/>
      <inertia ixx="0.0004147986555" ixy="-5.8e-05" ixz="4.5e-07" iyy="0.000623" iyz="-9.5e-07" izz="0.0004777986555"/>
    </inertial>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin xyz="0 -0.062 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="18" velocity="40"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RR_thigh">
    <inertial>
      <origin xyz="0 -0.01472278665 -0.01840348331" rpy="0 0 0"/>
      <mass value="0.689"/>
      <inertia ixx="0.002049199884" ixy="-0.000245" ixz="1.3e-05" iyy="0.002186243832" iyz="-1.769506531e-05" izz="0.0004539560522"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1045" rpy="0 0 0"/>
      <geometry>
        <box size="0.03 0.015 0.209"/>
      </geometry>
    </collision>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.209" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="28" velocity="25.7"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RR_calf">
    <inertial>
      <origin xyz="0 0 -0.061" rpy="0 0 0"/>
      <mass value="0.064"/>
      <inertia ixx="0.000245" ixy="0" ixz="0" iyy="0.000248" iyz="0" izz="6e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.0775" rpy="0 0 0"/>
      <geometry>
        <box size="0.016 0.016 0.155"/>
      </geometry>
    </collision>
  </link>
  <joint name="RR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.175" rpy="0 0 0"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
  <link name="RR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="1e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
    </collision>
  </link>

</robot>
