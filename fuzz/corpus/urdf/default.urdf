<?xml version="1.0"?>
<!-- justask's default robot: an upright cylinder 0.2 m in radius and 1.6 m tall standing on
     the floor, with its camera 1.5 m above the floor, like the Matterport panoramas.
     Conventions (scene/include/justask/scene/robot.h): the root link's frame is on the floor;
     base_link's collision cylinder gives the radius and the body's top; camera_link's origin
     gives the camera height; the <justask> element gives the camera intrinsics (pixels,
     vertical field of view in radians) and the largest step the robot climbs (metres).
     The same text is embedded in scene/src/robot.cpp (defaultRobotUrdf); keep them equal. -->
<robot name="justask_default">
  <justask camera_width="640" camera_height="480" vfov="1.0471975511965976" max_step="0.3"/>
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0.8" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.2" length="1.6"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0.8" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.2" length="1.6"/>
      </geometry>
    </collision>
  </link>
  <link name="camera_link"/>
  <joint name="camera_joint" type="fixed">
    <parent link="base_link"/>
    <child link="camera_link"/>
    <origin xyz="0 0 1.5" rpy="0 0 0"/>
  </joint>
</robot>
