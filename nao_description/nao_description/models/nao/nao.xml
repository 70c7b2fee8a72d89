<mujoco model="nao_h25_v6">
  <!-- NAO H25 (V6) humanoid, primitives only. How every number was derived: README.md. -->
  <compiler angle="radian" autolimits="true" inertiafromgeom="false"/>

  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <asset>
    <material name="white" rgba="0.92 0.92 0.9 1"/>
    <material name="grey" rgba="0.55 0.57 0.6 1"/>
    <material name="dark" rgba="0.1 0.1 0.12 1"/>
    <material name="accent" rgba="0.2 0.45 0.8 1"/>
  </asset>

  <default>
    <default class="nao">
      <joint damping="1.084" armature="0.045" frictionloss="0.03"/>
      <position inheritrange="1"/>
      <site group="5" size="0.005" rgba="1 0.5 0 0.6"/>
      <default class="visual">
        <geom group="2" contype="0" conaffinity="0"/>
      </default>
      <default class="collision">
        <geom group="3" rgba="0.6 0.3 0.3 0.4"/>
        <default class="foot">
          <geom type="box" condim="4" friction="1 0.03 0.0001"/>
        </default>
      </default>
      <default class="fsr">
        <site type="box" group="4" rgba="0.9 0.2 0.2 0.5"/>
      </default>
      <default class="head_yaw">
        <joint actuatorfrcrange="-1.547 1.547"/>
        <position kp="10.829" forcerange="-1.547 1.547"/>
      </default>
      <default class="head_pitch">
        <joint actuatorfrcrange="-1.532 1.532"/>
        <position kp="10.724" forcerange="-1.532 1.532"/>
      </default>
      <default class="shoulder_pitch">
        <joint actuatorfrcrange="-1.329 1.329"/>
        <position kp="9.303" forcerange="-1.329 1.329"/>
      </default>
      <default class="shoulder_roll">
        <joint actuatorfrcrange="-1.7835 1.7835"/>
        <position kp="12.4845" forcerange="-1.7835 1.7835"/>
      </default>
      <default class="elbow_yaw">
        <joint actuatorfrcrange="-1.547 1.547"/>
        <position kp="10.829" forcerange="-1.547 1.547"/>
      </default>
      <default class="elbow_roll">
        <joint actuatorfrcrange="-1.532 1.532"/>
        <position kp="10.724" forcerange="-1.532 1.532"/>
      </default>
      <default class="wrist_yaw">
        <joint actuatorfrcrange="-0.4075 0.4075"/>
        <position kp="2.8525" forcerange="-0.4075 0.4075"/>
      </default>
      <default class="hand">
        <joint actuatorfrcrange="-0.292 0.292"/>
        <position kp="2.044" forcerange="-0.292 0.292"/>
      </default>
      <default class="hip_yaw_pitch">
        <!-- one motor for both joints (the equality below): its reflected inertia, damping and
             friction split over the two, so the coupled motion sees them once -->
        <joint armature="0.002" damping="0.542" frictionloss="0.015"
               actuatorfrcrange="-8.37 8.37"/>
        <position kp="70.308" forcerange="-8.37 8.37"/>
      </default>
      <default class="hip_roll">
        <joint armature="0.004" actuatorfrcrange="-8.37 8.37"/>
        <position kp="70.308" forcerange="-8.37 8.37"/>
      </default>
      <default class="leg_pitch">
        <joint armature="0.002" actuatorfrcrange="-7.5575 7.5575"/>
        <position kp="63.483" forcerange="-7.5575 7.5575"/>
      </default>
      <default class="ankle_roll">
        <joint armature="0.004" actuatorfrcrange="-8.37 8.37"/>
        <position kp="70.308" forcerange="-8.37 8.37"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_link" childclass="nao" pos="0 0 0.33309">
      <freejoint name="root"/>
      <inertial pos="-0.00413 0 0.04342" mass="1.04956" diaginertia="0.003026231333 0.002527690333 0.001618071667"/>
      <geom class="visual" type="box" size="0.05 0.06 0.08" pos="-0.005 0 0.035" material="white"/>
      <geom class="visual" type="box" size="0.051 0.045 0.03" pos="-0.005 0 -0.035" material="grey"/>
      <geom class="collision" type="box" size="0.05 0.06 0.08" pos="-0.005 0 0.035"/>
      <site name="torso"/>
      <site name="imu" pos="-0.008 0.00606 0.027"/>
      <site name="imu_gyro" pos="-0.008 0.006 0.029"/>
      <body name="Neck" pos="0 0 0.1265">
        <inertial pos="-1e-05 0 -0.02742" mass="0.07842" diaginertia="1.5847375e-05 1.5847375e-05 5.228e-06"/>
        <joint name="HeadYaw" class="head_yaw" axis="0 0 1" range="-2.085668456133 2.085668456133"/>
        <geom class="visual" type="cylinder" size="0.018 0.012" pos="0 0 -0.004" material="grey"/>
        <body name="Head">
          <inertial pos="0.00109 0.00146 0.05719" mass="0.65973" diaginertia="0.00099509275 0.0008906355 0.00099509275"/>
          <joint name="HeadPitch" class="head_pitch" axis="0 1 0" range="-0.6719517620178 0.5148721293383"/>
          <geom class="visual" type="sphere" size="0.06" pos="-0.002 0 0.057" material="white"/>
          <geom class="collision" type="sphere" size="0.06" pos="-0.002 0 0.057"/>
          <site name="gaze" pos="0.05871 0 0.06364"/>
          <site name="CameraTop_frame" pos="0.05871 0 0.06364" quat="0.99994516936551214 0 0.010471784116245792 0"/>
          <site name="CameraTop_optical_frame" pos="0.05871 0 0.06364" quat="0.49473669262463316 -0.50520847674087899 0.50520847674087899 -0.49473669262463316"/>
          <camera name="CameraTop" pos="0.05871 0 0.06364" quat="0.50520847674087899 0.49473669262463316 -0.49473669262463316 -0.50520847674087899" fovy="42.5" resolution="640 480"/>
          <geom class="visual" type="sphere" size="0.006" pos="0.05871 0 0.06364" material="dark"/>
          <site name="CameraBottom_frame" pos="0.05071 0 0.01774" quat="0.94058480613044526 0 0.33955886452359402 0"/>
          <site name="CameraBottom_optical_frame" pos="0.05071 0 0.01774" quat="0.30051297080342565 -0.64007183532701972 0.64007183532701972 -0.30051297080342565"/>
          <camera name="CameraBottom" pos="0.05071 0 0.01774" quat="0.64007183532701972 0.30051297080342565 -0.30051297080342565 -0.64007183532701972" fovy="42.5" resolution="320 240"/>
          <geom class="visual" type="sphere" size="0.006" pos="0.05071 0 0.01774" material="dark"/>
          <site name="CameraDepth_frame" pos="0.0471 0 0.0914" quat="0.98480775301220813 0 0.17364817766693033 0"/>
          <site name="CameraDepth_optical_frame" pos="0.0471 0 0.0914" quat="0.40557978767263891 -0.57922796533956922 0.57922796533956922 -0.40557978767263891"/>
          <camera name="CameraDepth" pos="0.0471 0 0.0914" quat="0.57922796533956922 0.40557978767263891 -0.40557978767263891 -0.57922796533956922" fovy="45" resolution="320 240"/>
          <geom class="visual" type="sphere" size="0.006" pos="0.0471 0 0.0914" material="dark"/>
        </body>
      </body>
      <body name="LShoulder" pos="0 0.098 0.1">
        <inertial pos="-0.00165 -0.02663 0.00014" mass="0.09304" diaginertia="1.938333333e-05 1.3956e-05 1.938333333e-05"/>
        <joint name="LShoulderPitch" class="shoulder_pitch" axis="0 1 0" range="-2.085668456133 2.085668456133"/>
        <geom class="visual" type="sphere" size="0.026" material="grey"/>
        <body name="LBicep">
          <inertial pos="0.02455 0.00563 0.0033" mass="0.15777" diaginertia="8.019975e-05 0.0002550615 0.00026952375"/>
          <joint name="LShoulderRoll" class="shoulder_roll" axis="0 0 1" range="-0.314159265359 1.326450231516"/>
          <geom class="visual" type="capsule" size="0.026" fromto="0.02 0.01 0 0.08 0.01 0" material="white"/>
          <geom class="collision" type="capsule" size="0.026" fromto="0.02 0.01 0 0.08 0.01 0"/>
          <body name="LElbow" pos="0.105 0.015 0">
            <inertial pos="-0.02744 0 -0.00014" mass="0.06483" diaginertia="6.753125e-06 2.6202125e-05 2.6202125e-05"/>
            <joint name="LElbowYaw" class="elbow_yaw" axis="1 0 0" range="-2.085668456133 2.085668456133"/>
            <geom class="visual" type="sphere" size="0.021" material="grey"/>
            <body name="LForeArm">
              <inertial pos="0.02556 0.00281 0.00076" mass="0.07761" diaginertia="2.34446875e-05 3.3631e-05 3.63796875e-05"/>
              <joint name="LElbowRoll" class="elbow_roll" axis="0 0 1" range="-1.544616388015 -0.03490658503989"/>
              <geom class="visual" type="capsule" size="0.022" fromto="0.005 0 0 0.045 0 0" material="white"/>
              <geom class="collision" type="capsule" size="0.022" fromto="0.005 0 0 0.045 0 0"/>
              <body name="LWrist" pos="0.05595 0 0">
                <inertial pos="0.03184075606 -0.0009864537591 0.006151432892" mass="0.16533" diaginertia="6.23431875e-05 0.0001160754375 0.00012261975"/>
                <joint name="LWristYaw" class="wrist_yaw" axis="1 0 0" range="-1.823869068334 1.823869068334"/>
                <geom class="visual" type="box" size="0.032 0.022 0.02" pos="0.032 0 -0.004" material="grey"/>
                <geom class="collision" type="box" size="0.032 0.022 0.02" pos="0.032 0 -0.004"/>
                <site name="l_wrist"/>
                <site name="l_gripper" pos="0.05775 0 -0.01231"/>
                <body name="LFinger" pos="0.045 0 -0.01231">
                  <inertial pos="0.01 0 -0.01" mass="0.02" diaginertia="3.333333333e-06 1.333333333e-06 3.333333333e-06"/>
                  <joint name="LHand" class="hand" axis="0 -1 0" range="0 1"/>
                  <geom class="visual" type="capsule" size="0.008" fromto="0 0 0 0.02 0 -0.02" material="dark"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="LPelvis" pos="0 0.05 -0.085">
        <inertial pos="-0.00781 -0.01114 0.02661" mass="0.06981" diaginertia="2.10884375e-05 4.90124375e-05 4.654e-05"/>
        <joint name="LHipYawPitch" class="hip_yaw_pitch" axis="0 0.7071067811865475 -0.7071067811865475" range="-1.145285055159 0.7407177345464"/>
        <geom class="visual" type="cylinder" size="0.02 0.012" quat="0.38268343236508989 -0.92387953251128674 -0 -0" material="grey"/>
        <body name="LHip">
          <inertial pos="-0.01549 0.00029 -0.00515" mass="0.14053" diaginertia="2.488552083e-05 5.650477083e-05 5.269875e-05"/>
          <joint name="LHipRoll" class="hip_roll" axis="1 0 0" range="-0.3794345793836 0.7904596182282"/>
          <geom class="visual" type="sphere" size="0.028" material="grey"/>
          <body name="LThigh">
            <inertial pos="0.00138 0.00221 -0.05373" mass="0.38968" diaginertia="0.0005073958333 0.0004619331667 0.0003198623333"/>
            <joint name="LHipPitch" class="leg_pitch" axis="0 1 0" range="-1.535889741755 0.483979801578"/>
            <geom class="visual" type="capsule" size="0.032" fromto="0 0 -0.02 0 0 -0.08" material="white"/>
            <geom class="collision" type="capsule" size="0.032" fromto="0 0 -0.02 0 0 -0.08"/>
            <body name="LTibia" pos="0 0 -0.1">
              <inertial pos="0.00453 0.00225 -0.04936" mass="0.30142" diaginertia="0.0004100567917 0.0003799147917 0.0001821079167"/>
              <joint name="LKneePitch" class="leg_pitch" axis="0 1 0" range="-0.0923279174305 2.112546526614"/>
              <geom class="visual" type="capsule" size="0.028" fromto="0 0 -0.02 0 0 -0.085" material="white"/>
              <geom class="collision" type="capsule" size="0.028" fromto="0 0 -0.02 0 0 -0.085"/>
              <body name="LAnkle" pos="0 0 -0.1029">
                <inertial pos="0.00045 0.00029 0.00685" mass="0.13416" diaginertia="2.795e-05 5.8136e-05 5.031e-05"/>
                <joint name="LAnklePitch" class="leg_pitch" axis="0 1 0" range="-1.189441885234 0.9225810426042"/>
                <geom class="visual" type="sphere" size="0.022" material="grey"/>
                <body name="LFoot">
                  <inertial pos="0.02542 0.0033 -0.03239" mass="0.17184" diaginertia="8.3056e-05 0.000356926 0.000414206"/>
                  <joint name="LAnkleRoll" class="ankle_roll" axis="1 0 0" range="-0.3977605365295 0.7689920684287"/>
                  <geom name="l_foot_visual" class="visual" type="box" size="0.075 0.044395 0.015" pos="0.025 0.005625 -0.03019" material="white"/>
                  <geom name="l_foot" class="foot" size="0.075 0.044395 0.015" pos="0.025 0.005625 -0.03019"/>
                  <site name="l_ankle"/>
                  <site name="l_sole" pos="0 0 -0.04519"/>
                  <site name="LFsrFL_frame" class="fsr" pos="0.07025 0.0299 -0.04519" size="0.0328 0.0231 0.005"/>
                  <site name="LFsrFR_frame" class="fsr" pos="0.07025 -0.0231 -0.04519" size="0.0328 0.0187 0.005"/>
                  <site name="LFsrRL_frame" class="fsr" pos="-0.03025 0.0299 -0.04519" size="0.0228 0.0231 0.005"/>
                  <site name="LFsrRR_frame" class="fsr" pos="-0.02965 -0.0191 -0.04519" size="0.0234 0.0227 0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="RPelvis" pos="0 -0.05 -0.085">
        <inertial pos="-0.00781 0.01114 0.02661" mass="0.06981" diaginertia="2.10884375e-05 4.90124375e-05 4.654e-05"/>
        <joint name="RHipYawPitch" class="hip_yaw_pitch" axis="0 0.7071067811865475 0.7071067811865475" range="-1.145285055159 0.7407177345464"/>
        <geom class="visual" type="cylinder" size="0.02 0.012" quat="0.92387953251128674 -0.38268343236508978 0 0" material="grey"/>
        <body name="RHip">
          <inertial pos="-0.01549 -0.00029 -0.00515" mass="0.14053" diaginertia="2.488552083e-05 5.650477083e-05 5.269875e-05"/>
          <joint name="RHipRoll" class="hip_roll" axis="1 0 0" range="-0.7904596182282 0.3794345793836"/>
          <geom class="visual" type="sphere" size="0.028" material="grey"/>
          <body name="RThigh">
            <inertial pos="0.00138 -0.00221 -0.05373" mass="0.38968" diaginertia="0.0005073958333 0.0004619331667 0.0003198623333"/>
            <joint name="RHipPitch" class="leg_pitch" axis="0 1 0" range="-1.535889741755 0.483979801578"/>
            <geom class="visual" type="capsule" size="0.032" fromto="0 0 -0.02 0 0 -0.08" material="white"/>
            <geom class="collision" type="capsule" size="0.032" fromto="0 0 -0.02 0 0 -0.08"/>
            <body name="RTibia" pos="0 0 -0.1">
              <inertial pos="0.00453 -0.00225 -0.04936" mass="0.30142" diaginertia="0.0004100567917 0.0003799147917 0.0001821079167"/>
              <joint name="RKneePitch" class="leg_pitch" axis="0 1 0" range="-0.1029744258677 2.120051442398"/>
              <geom class="visual" type="capsule" size="0.028" fromto="0 0 -0.02 0 0 -0.085" material="white"/>
              <geom class="collision" type="capsule" size="0.028" fromto="0 0 -0.02 0 0 -0.085"/>
              <body name="RAnkle" pos="0 0 -0.1029">
                <inertial pos="0.00045 -0.00029 0.00685" mass="0.13416" diaginertia="2.795e-05 5.8136e-05 5.031e-05"/>
                <joint name="RAnklePitch" class="leg_pitch" axis="0 1 0" range="-1.186300292581 0.932005820565"/>
                <geom class="visual" type="sphere" size="0.022" material="grey"/>
                <body name="RFoot">
                  <inertial pos="0.02542 -0.0033 -0.03239" mass="0.17184" diaginertia="8.3056e-05 0.000356926 0.000414206"/>
                  <joint name="RAnkleRoll" class="ankle_roll" axis="1 0 0" range="-0.7689920684287 0.3979350694547"/>
                  <geom name="r_foot_visual" class="visual" type="box" size="0.075 0.044395 0.015" pos="0.025 -0.005625 -0.03019" material="white"/>
                  <geom name="r_foot" class="foot" size="0.075 0.044395 0.015" pos="0.025 -0.005625 -0.03019"/>
                  <site name="r_ankle"/>
                  <site name="r_sole" pos="0 0 -0.04519"/>
                  <site name="RFsrFL_frame" class="fsr" pos="0.07025 0.0231 -0.04519" size="0.0328 0.0187 0.005"/>
                  <site name="RFsrFR_frame" class="fsr" pos="0.07025 -0.0299 -0.04519" size="0.0328 0.0231 0.005"/>
                  <site name="RFsrRL_frame" class="fsr" pos="-0.03025 0.0191 -0.04519" size="0.0228 0.0227 0.005"/>
                  <site name="RFsrRR_frame" class="fsr" pos="-0.02965 -0.0299 -0.04519" size="0.0234 0.0231 0.005"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="RShoulder" pos="0 -0.098 0.1">
        <inertial pos="-0.00165 0.02663 0.00014" mass="0.09304" diaginertia="1.938333333e-05 1.3956e-05 1.938333333e-05"/>
        <joint name="RShoulderPitch" class="shoulder_pitch" axis="0 1 0" range="-2.085668456133 2.085668456133"/>
        <geom class="visual" type="sphere" size="0.026" material="grey"/>
        <body name="RBicep">
          <inertial pos="0.02455 -0.00563 0.0033" mass="0.15777" diaginertia="8.019975e-05 0.0002550615 0.00026952375"/>
          <joint name="RShoulderRoll" class="shoulder_roll" axis="0 0 1" range="-1.326450231516 0.314159265359"/>
          <geom class="visual" type="capsule" size="0.026" fromto="0.02 -0.01 0 0.08 -0.01 0" material="white"/>
          <geom class="collision" type="capsule" size="0.026" fromto="0.02 -0.01 0 0.08 -0.01 0"/>
          <body name="RElbow" pos="0.105 -0.015 0">
            <inertial pos="-0.02744 0 -0.00014" mass="0.06483" diaginertia="6.753125e-06 2.6202125e-05 2.6202125e-05"/>
            <joint name="RElbowYaw" class="elbow_yaw" axis="1 0 0" range="-2.085668456133 2.085668456133"/>
            <geom class="visual" type="sphere" size="0.021" material="grey"/>
            <body name="RForeArm">
              <inertial pos="0.02556 -0.00281 0.00076" mass="0.07761" diaginertia="2.34446875e-05 3.3631e-05 3.63796875e-05"/>
              <joint name="RElbowRoll" class="elbow_roll" axis="0 0 1" range="0.03490658503989 1.544616388015"/>
              <geom class="visual" type="capsule" size="0.022" fromto="0.005 0 0 0.045 0 0" material="white"/>
              <geom class="collision" type="capsule" size="0.022" fromto="0.005 0 0 0.045 0 0"/>
              <body name="RWrist" pos="0.05595 0 0">
                <inertial pos="0.03184075606 0.0009864537591 0.006151432892" mass="0.16533" diaginertia="6.23431875e-05 0.0001160754375 0.00012261975"/>
                <joint name="RWristYaw" class="wrist_yaw" axis="1 0 0" range="-1.823869068334 1.823869068334"/>
                <geom class="visual" type="box" size="0.032 0.022 0.02" pos="0.032 0 -0.004" material="grey"/>
                <geom class="collision" type="box" size="0.032 0.022 0.02" pos="0.032 0 -0.004"/>
                <site name="r_wrist"/>
                <site name="r_gripper" pos="0.05775 0 -0.01231"/>
                <body name="RFinger" pos="0.045 0 -0.01231">
                  <inertial pos="0.01 0 -0.01" mass="0.02" diaginertia="3.333333333e-06 1.333333333e-06 3.333333333e-06"/>
                  <joint name="RHand" class="hand" axis="0 -1 0" range="0 1"/>
                  <geom class="visual" type="capsule" size="0.008" fromto="0 0 0 0.02 0 -0.02" material="dark"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="base_link" body2="LThigh"/>
    <exclude body1="base_link" body2="LBicep"/>
    <exclude body1="LTibia" body2="LFoot"/>
    <exclude body1="LThigh" body2="LFoot"/>
    <exclude body1="LBicep" body2="LForeArm"/>
    <exclude body1="LBicep" body2="LWrist"/>
    <exclude body1="base_link" body2="RThigh"/>
    <exclude body1="base_link" body2="RBicep"/>
    <exclude body1="RTibia" body2="RFoot"/>
    <exclude body1="RThigh" body2="RFoot"/>
    <exclude body1="RBicep" body2="RForeArm"/>
    <exclude body1="RBicep" body2="RWrist"/>
    <exclude body1="base_link" body2="Head"/>
  </contact>

  <equality>
    <!-- One motor drives both hip yaw-pitch joints: RHipYawPitch = LHipYawPitch (a stiff
         constraint: time constant 5 ms instead of the default 20 ms, the coupling is rigid). -->
    <joint name="hip_yaw_pitch_coupling" joint1="RHipYawPitch" joint2="LHipYawPitch" polycoef="0 1 0 0 0"
           solref="0.005 1"/>
  </equality>

  <actuator>
    <position name="HeadYaw" class="head_yaw" joint="HeadYaw"/>
    <position name="HeadPitch" class="head_pitch" joint="HeadPitch"/>
    <position name="LShoulderPitch" class="shoulder_pitch" joint="LShoulderPitch"/>
    <position name="LShoulderRoll" class="shoulder_roll" joint="LShoulderRoll"/>
    <position name="LElbowYaw" class="elbow_yaw" joint="LElbowYaw"/>
    <position name="LElbowRoll" class="elbow_roll" joint="LElbowRoll"/>
    <position name="LWristYaw" class="wrist_yaw" joint="LWristYaw"/>
    <position name="LHand" class="hand" joint="LHand"/>
    <position name="LHipYawPitch" class="hip_yaw_pitch" joint="LHipYawPitch"/>
    <position name="LHipRoll" class="hip_roll" joint="LHipRoll"/>
    <position name="LHipPitch" class="leg_pitch" joint="LHipPitch"/>
    <position name="LKneePitch" class="leg_pitch" joint="LKneePitch"/>
    <position name="LAnklePitch" class="leg_pitch" joint="LAnklePitch"/>
    <position name="LAnkleRoll" class="ankle_roll" joint="LAnkleRoll"/>
    <position name="RHipRoll" class="hip_roll" joint="RHipRoll"/>
    <position name="RHipPitch" class="leg_pitch" joint="RHipPitch"/>
    <position name="RKneePitch" class="leg_pitch" joint="RKneePitch"/>
    <position name="RAnklePitch" class="leg_pitch" joint="RAnklePitch"/>
    <position name="RAnkleRoll" class="ankle_roll" joint="RAnkleRoll"/>
    <position name="RShoulderPitch" class="shoulder_pitch" joint="RShoulderPitch"/>
    <position name="RShoulderRoll" class="shoulder_roll" joint="RShoulderRoll"/>
    <position name="RElbowYaw" class="elbow_yaw" joint="RElbowYaw"/>
    <position name="RElbowRoll" class="elbow_roll" joint="RElbowRoll"/>
    <position name="RWristYaw" class="wrist_yaw" joint="RWristYaw"/>
    <position name="RHand" class="hand" joint="RHand"/>
  </actuator>

  <sensor>
    <framequat name="orientation" objtype="site" objname="imu"/>
    <gyro name="gyro" site="imu_gyro"/>
    <accelerometer name="accelerometer" site="imu"/>
    <velocimeter name="velocimeter" site="imu"/>
    <jointpos name="HeadYaw" joint="HeadYaw"/>
    <jointpos name="HeadPitch" joint="HeadPitch"/>
    <jointpos name="LShoulderPitch" joint="LShoulderPitch"/>
    <jointpos name="LShoulderRoll" joint="LShoulderRoll"/>
    <jointpos name="LElbowYaw" joint="LElbowYaw"/>
    <jointpos name="LElbowRoll" joint="LElbowRoll"/>
    <jointpos name="LWristYaw" joint="LWristYaw"/>
    <jointpos name="LHand" joint="LHand"/>
    <jointpos name="LHipYawPitch" joint="LHipYawPitch"/>
    <jointpos name="LHipRoll" joint="LHipRoll"/>
    <jointpos name="LHipPitch" joint="LHipPitch"/>
    <jointpos name="LKneePitch" joint="LKneePitch"/>
    <jointpos name="LAnklePitch" joint="LAnklePitch"/>
    <jointpos name="LAnkleRoll" joint="LAnkleRoll"/>
    <jointpos name="RHipRoll" joint="RHipRoll"/>
    <jointpos name="RHipPitch" joint="RHipPitch"/>
    <jointpos name="RKneePitch" joint="RKneePitch"/>
    <jointpos name="RAnklePitch" joint="RAnklePitch"/>
    <jointpos name="RAnkleRoll" joint="RAnkleRoll"/>
    <jointpos name="RShoulderPitch" joint="RShoulderPitch"/>
    <jointpos name="RShoulderRoll" joint="RShoulderRoll"/>
    <jointpos name="RElbowYaw" joint="RElbowYaw"/>
    <jointpos name="RElbowRoll" joint="RElbowRoll"/>
    <jointpos name="RWristYaw" joint="RWristYaw"/>
    <jointpos name="RHand" joint="RHand"/>
    <touch name="LFsrFL" site="LFsrFL_frame"/>
    <touch name="LFsrFR" site="LFsrFR_frame"/>
    <touch name="LFsrRL" site="LFsrRL_frame"/>
    <touch name="LFsrRR" site="LFsrRR_frame"/>
    <touch name="RFsrFL" site="RFsrFL_frame"/>
    <touch name="RFsrFR" site="RFsrFR_frame"/>
    <touch name="RFsrRL" site="RFsrRL_frame"/>
    <touch name="RFsrRR" site="RFsrRR_frame"/>
  </sensor>

  <keyframe>
    <!-- home: NAOqi zero pose (ElbowRoll at its limit nearest 0). stand: arms down, knees 0.3 rad.
         crouch: walk-ready, knees 0.9 rad. Base heights put both soles exactly on z = 0. -->
    <key name="home"
      qpos="0 0 0.33309 1 0 0 0 0 0 0 0 0 -0.03490658503989 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0.03490658503989 0 0"
      ctrl="0 0 0 0 0 -0.03490658503989 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0.03490658503989 0 0"/>
    <key name="stand"
      qpos="0 0 0.3308116517132 1 0 0 0 0 0 1.45 0.2 -1.2 -0.45 0 0.25 0 0 -0.15 0.3 -0.15 0 0 0 -0.15 0.3 -0.15 0 1.45 -0.2 1.2 0.45 0 0.25"
      ctrl="0 0 1.45 0.2 -1.2 -0.45 0 0.25 0 0 -0.15 0.3 -0.15 0 0 -0.15 0.3 -0.15 0 1.45 -0.2 1.2 0.45 0 0.25"/>
    <key name="crouch"
      qpos="0 0 0.3128907170674 1 0 0 0 0 0 1.45 0.2 -1.2 -0.45 0 0.25 0 0 -0.45 0.9 -0.45 0 0 0 -0.45 0.9 -0.45 0 1.45 -0.2 1.2 0.45 0 0.25"
      ctrl="0 0 1.45 0.2 -1.2 -0.45 0 0.25 0 0 -0.45 0.9 -0.45 0 0 -0.45 0.9 -0.45 0 1.45 -0.2 1.2 0.45 0 0.25"/>
  </keyframe>
</mujoco>
