#pragma once
// The robot and its camera, from a URDF description (urdfdom).
//
// What loadRobot reads from the URDF:
// - Floor: the frame of the URDF's root link is on the floor (so a `base_footprint` root with
//   `base_link` above it works; when `base_link` is the root, its origin is on the floor).
//   Link poses are the joint origins composed from the root (joints at their zero position).
// - `base_link` (required) with a <collision> cylinder (the first one): baseRadius = its
//   radius; bodyHeight = the height of the cylinder's top above the floor (floor offset of
//   base_link + collision origin z + length / 2). The cylinder must be upright.
// - `camera_link` (required): cameraHeight = the z of its origin above the floor, composed
//   through every joint from the root (intermediate links allowed).
// - Camera intrinsics and the climbing step have no standard place in URDF; justask reads them
//   from an optional element anywhere in the file (other URDF tools ignore it):
//     <justask camera_width="640" camera_height="480" vfov="1.0471975511965976" max_step="0.3"/>
//   camera_width / camera_height in pixels (> 0), vfov = vertical field of view in radians
//   (0 < vfov < pi), max_step in metres (>= 0). Missing attributes (or a missing element) keep
//   the Robot defaults below; an unknown attribute is an error.
// assets/robots/default.urdf is the default robot; defaultRobotUrdf() is a copy of its text.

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

/// Loads a robot from a URDF file. Throws IoError when it cannot be read and FormatError naming
/// the file and the missing or bad link, geometry or value.
Robot loadRobot(const std::string& urdfPath);
/// Parses URDF text; `source` names it in messages (like a file name).
Robot parseRobotUrdf(const std::string& urdfText, const std::string& source);
/// The project's default robot (parsed from defaultRobotUrdf(), the same as
/// assets/robots/default.urdf): camera at 1.5 m, radius 0.2 m, body 1.6 m, step 0.3 m,
/// 640x480, vfov 60 degrees.
Robot defaultRobot();
/// The default robot's URDF text (a copy of assets/robots/default.urdf).
const char* defaultRobotUrdf();

}  // namespace justask::scene
