<!-- brickkit's Franka Emika Panda (FER) with the Franka Hand, for MuJoCo 2.2.2.
     The same arm as models/panda/panda.urdf: bodies are named as the URDF links, joints as the
     URDF joints, body frames are the URDF link frames (joint origins from
     /work/shared/reference/panda.md), inertials are Gaz et al. 2019 (panda.md).
     Loadable on its own, and includable at the top level of a scene with
     <include file="panda.xml"/>: no keyframe (the home pose is brickkit::kHomeQ in
     include/brickkit/panda.hpp), classes and materials prefixed "panda", no meshes or textures.
     panda_link0 is the base frame B at the world origin (the scene puts the table top at z=0).
     Gripper: the two finger joints are tied by an equality; the actuator "gripper" is a position
     servo on the tendon finger_width = finger_joint1 + finger_joint2 (0..0.08 m). -->
<mujoco model="panda">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicit" cone="elliptic" impratio="10"/>
  <size njmax="2000" nconmax="500"/>

  <default>
    <default class="panda">
      <joint armature="0.1" damping="1" axis="0 0 1"/>
      <general dyntype="none" biastype="affine"/>
      <!-- Arm links: collide with the world (contype 1 objects) and with each other, except the
           pairs excluded below; visible in group 2 (visual) and 3 (collision) alike. -->
      <geom type="capsule" material="panda_white" condim="3" group="2"/>
      <default class="panda_finger">
        <joint type="slide" axis="0 1 0" range="0 0.04" armature="0.01" damping="1"/>
        <geom type="box" material="panda_grey"/>
        <default class="panda_pad">
          <geom type="box" condim="4" friction="1 0.005 0.0001" priority="1" solref="0.004 1"
                solimp="0.99 0.999 0.001" material="panda_pad"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <material name="panda_white" rgba="0.95 0.95 0.95 1"/>
    <material name="panda_grey" rgba="0.25 0.25 0.27 1"/>
    <material name="panda_pad" rgba="0.1 0.1 0.1 1"/>
  </asset>

  <worldbody>
    <body name="panda_link0" childclass="panda">
      <inertial pos="-0.041018 -0.00014 0.049974" mass="0.629769"
                fullinertia="0.00315 0.00388 0.004285 8.29e-7 0.00015 8.23e-6"/>
      <geom name="panda_link0_c" fromto="0 0 0.06 0 0 0.14" size="0.06"/>
      <body name="panda_link1" pos="0 0 0.333">
        <inertial pos="0.003875 0.002081 -0.04762" mass="4.970684"
                  fullinertia="0.70337 0.70661 0.009117 -0.000139 0.006772 0.019169"/>
        <joint name="panda_joint1" range="-2.8973 2.8973"/>
        <geom name="panda_link1_c" fromto="0 0 -0.18 0 0 -0.06" size="0.06"/>
        <body name="panda_link2" euler="-1.5707963267948966 0 0">
          <inertial pos="-0.003141 -0.02872 0.003495" mass="0.646926"
                    fullinertia="0.007962 0.02811 0.025995 -0.003925 0.010254 0.000704"/>
          <joint name="panda_joint2" range="-1.7628 1.7628"/>
          <geom name="panda_link2_c" fromto="0 0 0 0 -0.2 0" size="0.06"/>
          <body name="panda_link3" pos="0 -0.316 0" euler="1.5707963267948966 0 0">
            <inertial pos="0.027518 0.039252 -0.066502" mass="3.228604"
                      fullinertia="0.037242 0.036155 0.01083 -0.004761 -0.011396 -0.012805"/>
            <joint name="panda_joint3" range="-2.8973 2.8973"/>
            <geom name="panda_link3_c" fromto="0 0 -0.15 0 0 0" size="0.06"/>
            <body name="panda_link4" pos="0.0825 0 0" euler="1.5707963267948966 0 0">
              <inertial pos="-0.05317 0.104419 0.027454" mass="3.587895"
                        fullinertia="0.025853 0.019552 0.028323 0.007796 -0.001332 0.008641"/>
              <joint name="panda_joint4" range="-3.0718 -0.0698"/>
              <geom name="panda_link4_c" fromto="0 0 -0.055 0 0 0.055" size="0.06"/>
              <body name="panda_link5" pos="-0.0825 0.384 0" euler="-1.5707963267948966 0 0">
                <inertial pos="-0.011953 0.041065 -0.038437" mass="1.225946"
                          fullinertia="0.035549 0.029474 0.008627 -0.002117 -0.004037 0.000229"/>
                <joint name="panda_joint5" range="-2.8973 2.8973"/>
                <geom name="panda_link5_c" fromto="0 0 -0.26 0 0 0" size="0.055"/>
                <body name="panda_link6" euler="1.5707963267948966 0 0">
                  <inertial pos="0.060149 -0.014117 -0.010517" mass="1.666555"
                            fullinertia="0.001964 0.004354 0.005433 0.000109 -0.001158 0.000341"/>
                  <joint name="panda_joint6" range="-0.0175 3.7525"/>
                  <geom name="panda_link6_c" fromto="0 0 -0.05 0 0 0.03" size="0.05"/>
                  <body name="panda_link7" pos="0.088 0 0" euler="1.5707963267948966 0 0">
                    <inertial pos="0.010517 -0.004252 0.061597" mass="0.735522"
                              fullinertia="0.012516 0.010027 0.004815 -0.000428 -0.001196 -0.000741"/>
                    <joint name="panda_joint7" range="-2.8973 2.8973"/>
                    <geom name="panda_link7_c" fromto="0 0 -0.02 0 0 0.08" size="0.045"
                          material="panda_grey"/>
                    <body name="panda_link8" pos="0 0 0.107">
                      <body name="panda_hand" euler="0 0 -0.7853981633974483">
                        <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.001 0.0025 0.0017"/>
                        <geom name="panda_hand_c" type="box" pos="0 0 0.03" size="0.03 0.1 0.03"/>
                        <site name="tcp" pos="0 0 0.1034" size="0.005" rgba="1 0 0 0.5" group="4"/>
                        <body name="panda_leftfinger" pos="0 0 0.0584" childclass="panda_finger">
                          <inertial pos="0 0 0" mass="0.015" diaginertia="2.375e-6 2.375e-6 7.5e-7"/>
                          <joint name="panda_finger_joint1"/>
                          <geom name="panda_leftfinger_c" pos="0 0.012 0.02" size="0.01 0.01 0.02"/>
                          <geom name="panda_leftfinger_pad" class="panda_pad" pos="0 0.005 0.045"
                                size="0.009 0.005 0.009"/>
                        </body>
                        <body name="panda_rightfinger" pos="0 0 0.0584" euler="0 0 3.141592653589793"
                              childclass="panda_finger">
                          <inertial pos="0 0 0" mass="0.015" diaginertia="2.375e-6 2.375e-6 7.5e-7"/>
                          <joint name="panda_finger_joint2"/>
                          <geom name="panda_rightfinger_c" pos="0 0.012 0.02" size="0.01 0.01 0.02"/>
                          <geom name="panda_rightfinger_pad" class="panda_pad" pos="0 0.005 0.045"
                                size="0.009 0.005 0.009"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- MuJoCo filters parent-child pairs, but not with panda_link0 (it is welded to the world).
       The other pairs are two joints apart and touch near the joint housings. -->
  <contact>
    <exclude body1="panda_link0" body2="panda_link1"/>
    <exclude body1="panda_link0" body2="panda_link2"/>
    <exclude body1="panda_link1" body2="panda_link3"/>
    <exclude body1="panda_link2" body2="panda_link4"/>
    <exclude body1="panda_link3" body2="panda_link5"/>
    <exclude body1="panda_link4" body2="panda_link6"/>
    <exclude body1="panda_link5" body2="panda_link7"/>
    <exclude body1="panda_link6" body2="panda_hand"/>
    <exclude body1="panda_link7" body2="panda_hand"/>
    <exclude body1="panda_link7" body2="panda_leftfinger"/>
    <exclude body1="panda_link7" body2="panda_rightfinger"/>
    <exclude body1="panda_leftfinger" body2="panda_rightfinger"/>
  </contact>

  <tendon>
    <fixed name="finger_width">
      <joint joint="panda_finger_joint1" coef="1"/>
      <joint joint="panda_finger_joint2" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <joint name="panda_finger_equal" joint1="panda_finger_joint1" joint2="panda_finger_joint2"
           polycoef="0 1 0 0 0" solref="0.005 1" solimp="0.95 0.99 0.001"/>
  </equality>

  <!-- Position servos: force = kp (ctrl - q) - kv qdot. -->
  <actuator>
    <general name="actuator1" class="panda" joint="panda_joint1" gainprm="4500" biasprm="0 -4500 -450"
             ctrlrange="-2.8973 2.8973" forcerange="-87 87"/>
    <general name="actuator2" class="panda" joint="panda_joint2" gainprm="4500" biasprm="0 -4500 -450"
             ctrlrange="-1.7628 1.7628" forcerange="-87 87"/>
    <general name="actuator3" class="panda" joint="panda_joint3" gainprm="3500" biasprm="0 -3500 -350"
             ctrlrange="-2.8973 2.8973" forcerange="-87 87"/>
    <general name="actuator4" class="panda" joint="panda_joint4" gainprm="3500" biasprm="0 -3500 -350"
             ctrlrange="-3.0718 -0.0698" forcerange="-87 87"/>
    <general name="actuator5" class="panda" joint="panda_joint5" gainprm="2000" biasprm="0 -2000 -200"
             ctrlrange="-2.8973 2.8973" forcerange="-12 12"/>
    <general name="actuator6" class="panda" joint="panda_joint6" gainprm="2000" biasprm="0 -2000 -200"
             ctrlrange="-0.0175 3.7525" forcerange="-12 12"/>
    <general name="actuator7" class="panda" joint="panda_joint7" gainprm="2000" biasprm="0 -2000 -200"
             ctrlrange="-2.8973 2.8973" forcerange="-12 12"/>
    <general name="gripper" class="panda" tendon="finger_width" gainprm="2000" biasprm="0 -2000 -50"
             ctrlrange="0 0.08" forcerange="-20 20"/>
  </actuator>
</mujoco>
