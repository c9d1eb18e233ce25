<?xml version="1.0"?>
<!--
  Unitree Go1, authored for pronk from published figures. Primitive shapes only (no meshes).
  Layout: root link "base" is the trunk (no dummy root). Per leg L in FL FR RL RR: links L_hip, L_thigh,
  L_calf, L_foot; revolute L_hip_joint (axis +x), L_thigh_joint (axis +y), L_calf_joint (axis +y);
  fixed L_foot_fixed (foot centre at the calf tip). Positive thigh angle swings the leg backwards; calf negative.

  WHICH GO1 SOURCE: Go1 figures differ between sources. This file uses the newest revision of
    unitreerobotics/unitree_ros robots/go1_description/urdf/go1.urdf
    (commit 4590b76ec8fb2412cdbe21c82044a07131e181e3) for ALL inertial figures, kinematics and joint limits,
    taking its trunk/hip/thigh/calf/foot links and leaving out the twelve separate 0.089 kg "rotor" links that
    revision adds (the same link masses without rotors sum to the published ~12 kg; model rotor inertia with
    the pd.armature setting instead). Alternatives we did NOT use:
    - MuJoCo Menagerie unitree_go1/go1.xml: same revision with the thigh and calf rotors lumped into hip and
      thigh (hip 0.68, thigh 1.009, calf+foot 0.195862 kg, foot radius 0.023), total 12.74 kg.
    - unitree_ros go1_description/xacro/const.xacro (older): trunk 4.8, hip 0.510, thigh 0.899, calf 0.158 kg
      (11.31 kg); walk-these-ways resources/robots/go1/urdf/go1.urdf uses these with A1 joint limits.
    - an older go1.urdf revision (commit 2e8877329ccb): trunk 5.204 with other inertia, calf 0.131 kg,
      hip +-60 deg, calf effort 23.7 N m.
    - Unitree datasheet: about 12 kg; no link-level figures.
  * Masses/CoM/inertias (trunk 5.204, hip 0.591, thigh 0.92, calf 0.135862, foot 0.06 kg): go1.urdf above.
    Right legs mirror the left in y and rear hips mirror the front in x (as published); the calf inertial is
    identical on all four legs in that file and is kept so.
  * Kinematics: hip joints at x +-0.1881, y +-0.04675; thigh lateral offset 0.08; thigh 0.213 m; calf 0.213 m.
  * Foot sphere radius 0.02 m, mass 0.06 kg: go1.urdf above.
  * Limits: hip +-0.863, thigh -0.686 to 4.501, calf -2.818 to -0.888 rad; effort 23.7 / 23.7 / 35.55 N m;
    velocity 30.1 / 30.1 / 20.06 rad/s (knee has the extra 1.5:1 reduction): go1.urdf above, same in Menagerie.
  * Collision: base box 0.3762 x 0.0935 x 0.114 m, thigh box 0.034 x 0.0245, calf box 0.016 x 0.016: go1.urdf.
  Total mass (sum of all links): 12.031 kg (published Go1 mass: about 12 kg).
-->
<robot name="go1">

  <link name="base">
    <inertial>
      <origin xyz="0.0223 0.002 -0.0005" rpy="0 0 0"/>
      <mass value="5.204"/>
      <inertia ixx="0.0168128557" ixy="-0.0002296769" ixz="-0.0002945293" iyy="0.063009565" iyz="-4.18731e-05" izz="0.0716547275"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.3762 0.0935 0.114"/>
      </geometry>
    </collision>
  </link>

  <!-- FL leg -->
  <joint name="FL_hip_joint" type="revolute">
    <origin xyz="0.1881 0.04675 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FL_hip">
    <inertial>
      <origin xyz="-0.005657 -0.008752 -0.000102" rpy="0 0 0"/>
      <mass value="0.591"/>
      <inertia ixx="0.000334008405" ixy="-1.0826066e-05" ixz="1.290732e-06" iyy="0.000619101213" iyz="1.643194e-06" izz="0.00040057614"/>
    </inertial>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="-0.003342 -0.018054 -0.033451" rpy="0 0 0"/>
      <mass value="0.92"/>
      <inertia ixx="0.004431760472" ixy="5.7496807e-05" ixz="-0.000218457134" iyy="0.004485671726" iyz="0.000572001265" izz="0.000740309489"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry>
        <box size="0.034 0.0245 0.213"/>
      </geometry>
    </collision>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FL_calf">
    <inertial>
      <origin xyz="0.006197 0.001408 -0.116695" rpy="0 0 0"/>
      <mass value="0.135862"/>
      <inertia ixx="0.001088793059" ixy="-2.55679e-07" ixz="7.117814e-06" iyy="0.001100428748" iyz="2.077264e-06" izz="2.4787446e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.0965" rpy="0 0 0"/>
      <geometry>
        <box size="0.016 0.016 0.193"/>
      </geometry>
    </collision>
  </link>
  <joint name="FL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>
  <link name="FL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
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
    <origin xyz="0.1881 -0.04675 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FR_hip">
    <inertial>
      <origin xyz="-0.005657 0.008752 -0.000102" rpy="0 0 0"/>
      <mass value="0.591"/>
      <inertia ixx="0.000334008405" ixy="1.0826066e-05" ixz="1.290732e-06" iyy="0.000619101213" iyz="-1.643194e-06" izz="0.00040057614"/>
    </inertial>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="-0.003342 0.018054 -0.033451" rpy="0 0 0"/>
      <mass value="0.92"/>
      <inertia ixx="0.004431760472" ixy="-5.7496807e-05" ixz="-0.000218457134" iyy="0.004485671726" iyz="-0.000572001265" izz="0.000740309489"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry>
        <box size="0.034 0.0245 0.213"/>
      </geometry>
    </collision>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="FR_calf">
    <inertial>
      <origin xyz="0.006197 0.001408 -0.116695" rpy="0 0 0"/>
      <mass value="0.135862"/>
      <inertia ixx="0.001088793059" ixy="-2.55679e-07" ixz="7.117814e-06" iyy="0.001100428748" iyz="2.077264e-06" izz="2.4787446e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.0965" rpy="0 0 0"/>
      <geometry>
        <box size="0.016 0.016 0.193"/>
      </geometry>
    </collision>
  </link>
  <joint name="FR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <link name="FR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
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
    <origin xyz="-0.1881 0.04675 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RL_hip">
    <inertial>
      <origin xyz="0.005657 -0.008752 -0.000102" rpy="0 0 0"/>
      <mass value="0.591"/>
      <inertia ixx="0.000334008405" ixy="1.0826066e-05" ixz="-1.290732e-06" iyy="0.000619101213" iyz="1.643194e-06" izz="0.00040057614"/>
    </inertial>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RL_thigh">
    <inertial>
      <origin xyz="-0.003342 -0.018054 -0.033451" rpy="0 0 0"/>
      <mass value="0.92"/>
      <inertia ixx="0.004431760472" ixy="5.7496807e-05" ixz="-0.000218457134" iyy="0.004485671726" iyz="0.000572001265" izz="0.000740309489"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry>
        <box size="0.034 0.0245 0.213"/>
      </geometry>
    </collision>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RL_calf">
    <inertial>
      <origin xyz="0.006197 0.001408 -0.116695" rpy="0 0 0"/>
      <mass value="0.135862"/>
      <inertia ixx="0.001088793059" ixy="-2.55679e-07" ixz="7.117814e-06" iyy="0.001100428748" iyz="2.077264e-06" izz="2.4787446e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.0965" rpy="0 0 0"/>
      <geometry>
        <box size="0.016 0.016 0.193"/>
      </geometry>
    </collision>
  </link>
  <joint name="RL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
  <link name="RL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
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
    <origin xyz="-0.1881 -0.04675 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.863" upper="0.863" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RR_hip">
    <inertial>
      <origin xyz="0.005657 0.008752 -0.000102" rpy="0 0 0"/>
      <mass value="0.591"/>
      <inertia ixx="0.000334008405" ixy="-1.0826066e-05" ixz="-1.290732e-06" iyy="0.000619101213" iyz="-1.643194e-06" izz="0.00040057614"/>
    </inertial>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.686" upper="4.501" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RR_thigh">
    <inertial>
      <origin xyz="-0.003342 0.018054 -0.033451" rpy="0 0 0"/>
      <mass value="0.92"/>
      <inertia ixx="0.004431760472" ixy="-5.7496807e-05" ixz="-0.000218457134" iyy="0.004485671726" iyz="-0.000572001265" izz="0.000740309489"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 0 0"/>
      <geometry>
        <box size="0.034 0.0245 0.213"/>
      </geometry>
    </collision>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.818" upper="-0.888" effort="35.55" velocity="20.06"/>
    <dynamics damping="0.0" friction="0.0"/>
  </joint>
  <link name="RR_calf">
    <inertial>
      <origin xyz="0.006197 0.001408 -0.116695" rpy="0 0 0"/>
      <mass value="0.135862"/>
      <inertia ixx="0.001088793059" ixy="-2.55679e-07" ixz="7.117814e-06" iyy="0.001100428748" iyz="2.077264e-06" izz="2.4787446e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.0965" rpy="0 0 0"/>
      <geometry>
        <box size="0.016 0.016 0.193"/>
      </geometry>
    </collision>
  </link>
  <joint name="RR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
  <link name="RR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <sphere radius="0.02"/>
      </geometry>
    </collision>
  </link>

</robot>
