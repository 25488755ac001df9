#pragma once
// The robot and its camera, from a URDF description (urdfdom).
//
// Conventions of the URDF: a link named `base_link` whose collision geometry is a cylinder
// (radius = base radius, length = body height used for clearance), and a fixed joint from
// `base_link` to a link named `camera_link` whose origin z is the camera height above the
// floor. Camera intrinsics are read from the `camera_link`'s <sensor>-free convention:
// a <justask_camera width=".." height=".." vfov=".."/> element inside the <robot> is not
// standard URDF, so intrinsics are given as the robot-level XML comment-free attributes
// documented in assets/robots/default.urdf (see loadRobot).

#include <string>

namespace justask::scene {

struct Robot {
  std::string name = "default";
  double cameraHeight = 1.5;  ///< camera above the floor, metres (Matterport panoramas: about 1.5)
  double baseRadius = 0.2;    ///< metres, for clearance sweeps
  double bodyHeight = 1.6;    ///< metres, the swept cylinder's height
  double maxStep = 0.3;       ///< largest height step the robot climbs, metres
  int imageWidth = 640;       ///< camera pixels
  int imageHeight = 480;
  double vfov = 1.0471975511965976;  ///< vertical field of view, radians (60 degrees)
};

/// Loads a robot from a URDF file. Throws IoError / FormatError naming the file and the
/// missing link, joint or value.
Robot loadRobot(const std::string& urdfPath);
/// The project's default robot (the same as assets/robots/default.urdf): camera at 1.5 m.
Robot defaultRobot();
/// The default robot's URDF text.
const char* defaultRobotUrdf();

}  // namespace justask::scene
