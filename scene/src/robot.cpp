#include "justask/scene/robot.h"

#include <cmath>
#include <cstdlib>
#include <exception>
#include <map>
#include <vector>

#include <urdf_parser/urdf_parser.h>

#include "justask/core/error.h"
#include "justask/core/file_util.h"

namespace justask::scene {

namespace {

// A copy of assets/robots/default.urdf (a test checks that both give the same robot).
constexpr const char* kDefaultUrdf = R"URDF(<?xml version="1.0"?>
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
)URDF";

/// A rigid transform (urdf::Pose without its operators).
struct Frame {
  urdf::Vector3 p;
  urdf::Rotation r;
};

Frame compose(const Frame& a, const urdf::Pose& b) {
  const urdf::Vector3 q = a.r * b.position;
  Frame out;
  out.p.x = a.p.x + q.x;
  out.p.y = a.p.y + q.y;
  out.p.z = a.p.z + q.z;
  out.r = a.r * b.rotation;
  return out;
}

/// Pose of `link` in the root link's frame (the floor), composing the joint origins.
Frame linkFrame(const urdf::Link& link) {
  std::vector<const urdf::Pose*> chain;
  for (const urdf::Link* l = &link; l && l->parent_joint; l = l->getParent().get()) {
    chain.push_back(&l->parent_joint->parent_to_joint_origin_transform);
  }
  Frame f;  // identity
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) f = compose(f, **it);
  return f;
}

// --- the <justask .../> element: a minimal scan of XML that urdfdom has already parsed ---

std::string decodeEntities(const std::string& s) {
  static const std::pair<const char*, char> kEntities[] = {
      {"&lt;", '<'}, {"&gt;", '>'}, {"&amp;", '&'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (size_t i = 0; i < s.size();) {
    bool done = false;
    if (s[i] == '&') {
      for (const auto& e : kEntities) {
        const size_t n = std::char_traits<char>::length(e.first);
        if (s.compare(i, n, e.first) == 0) {
          out += e.second;
          i += n;
          done = true;
          break;
        }
      }
    }
    if (!done) out += s[i++];
  }
  return out;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

/// The attributes of every start tag named `name` in well-formed XML, skipping comments,
/// CDATA sections, processing instructions, declarations and end tags.
std::vector<std::map<std::string, std::string>> findElements(const std::string& xml, const std::string& name) {
  std::vector<std::map<std::string, std::string>> found;
  size_t i = 0;
  auto skipPast = [&](const char* end) {
    const size_t k = xml.find(end, i);
    i = k == std::string::npos ? xml.size() : k + std::char_traits<char>::length(end);
  };
  while ((i = xml.find('<', i)) != std::string::npos) {
    if (xml.compare(i, 4, "<!--") == 0) {
      skipPast("-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      skipPast("]]>");
    } else if (xml.compare(i, 2, "<?") == 0) {
      skipPast("?>");
    } else if (xml.compare(i, 2, "<!") == 0 || xml.compare(i, 2, "</") == 0) {
      skipPast(">");
    } else {
      ++i;
      const size_t nameStart = i;
      while (i < xml.size() && !isSpace(xml[i]) && xml[i] != '/' && xml[i] != '>') ++i;
      const std::string tag = xml.substr(nameStart, i - nameStart);
      std::map<std::string, std::string> attrs;
      while (i < xml.size()) {
        while (i < xml.size() && isSpace(xml[i])) ++i;
        if (i >= xml.size() || xml[i] == '>' || xml[i] == '/') break;
        const size_t keyStart = i;
        while (i < xml.size() && !isSpace(xml[i]) && xml[i] != '=' && xml[i] != '>' && xml[i] != '/') ++i;
        const std::string key = xml.substr(keyStart, i - keyStart);
        while (i < xml.size() && isSpace(xml[i])) ++i;
        if (i >= xml.size() || xml[i] != '=') break;
        ++i;
        while (i < xml.size() && isSpace(xml[i])) ++i;
        if (i >= xml.size() || (xml[i] != '"' && xml[i] != '\'')) break;
        const char quote = xml[i++];
        const size_t valueEnd = xml.find(quote, i);
        if (valueEnd == std::string::npos) break;
        attrs[key] = decodeEntities(xml.substr(i, valueEnd - i));
        i = valueEnd + 1;
      }
      skipPast(">");
      if (tag == name) found.push_back(std::move(attrs));
    }
  }
  return found;
}

/// Largest robot size accepted, metres (radius, body, camera height, step).
constexpr double kMaxRobotMetres = 100.0;
const std::string kMaxText = "100 m";

double parseNumber(const std::string& source, const std::string& key, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v)) {
    throw FormatError(source, "<justask> attribute '" + key + "'", "not a number: '" + text + "'");
  }
  return v;
}

void readJustaskElement(const std::string& xml, const std::string& source, Robot& robot) {
  const auto elements = findElements(xml, "justask");
  if (elements.empty()) return;
  if (elements.size() > 1) throw FormatError(source, "<justask>", "more than one <justask> element");
  for (const auto& [key, text] : elements.front()) {
    const double v = parseNumber(source, key, text);
    const std::string where = "<justask> attribute '" + key + "'";
    if (key == "camera_width" || key == "camera_height") {
      if (v < 1 || v > 65536 || v != std::floor(v)) {
        throw FormatError(source, where, "expected a positive whole number of pixels, got '" + text + "'");
      }
      (key == "camera_width" ? robot.imageWidth : robot.imageHeight) = int(v);
    } else if (key == "vfov") {
      if (!(v > 0 && v < 3.14159265358979323846)) {
        throw FormatError(source, where, "expected a vertical field of view in radians in (0, pi), got '" + text + "'");
      }
      robot.vfov = v;
    } else if (key == "max_step") {
      if (v < 0 || v > kMaxRobotMetres) {
        throw FormatError(source, where, "expected a step height in [0, 100] metres, got '" + text + "'");
      }
      robot.maxStep = v;
    } else {
      throw FormatError(source, where, "unknown attribute (expected camera_width, camera_height, vfov, max_step)");
    }
  }
}

}  // namespace

Robot parseRobotUrdf(const std::string& urdfText, const std::string& source) {
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(urdfText);
  } catch (const std::exception& e) {
    throw FormatError(source, "", std::string("not a valid URDF: ") + e.what());
  }
  if (!model) throw FormatError(source, "", "not a valid URDF (urdfdom could not parse it)");
  Robot robot;
  robot.name = model->getName();

  const urdf::LinkConstSharedPtr base = model->getLink("base_link");
  if (!base) {
    throw FormatError(source, "link 'base_link'", "missing (its collision cylinder gives the robot's radius and height)");
  }
  const urdf::Cylinder* cylinder = nullptr;
  const urdf::Collision* collision = nullptr;
  for (const auto& c : base->collision_array) {
    if (c && c->geometry && c->geometry->type == urdf::Geometry::CYLINDER) {
      cylinder = static_cast<const urdf::Cylinder*>(c->geometry.get());
      collision = c.get();
      break;
    }
  }
  if (!cylinder) throw FormatError(source, "link 'base_link'", "has no <collision> cylinder");
  if (!(cylinder->radius > 0) || !(cylinder->length > 0)) {
    throw FormatError(source, "link 'base_link' collision cylinder", "radius and length must be positive");
  }
  // Finite is not enough: a 1e38 m robot overflows the clearance geometry (Embree asserts).
  if (cylinder->radius > kMaxRobotMetres || cylinder->length > kMaxRobotMetres) {
    throw FormatError(source, "link 'base_link' collision cylinder",
                      "radius " + std::to_string(cylinder->radius) + " m and length " +
                          std::to_string(cylinder->length) + " m must be at most " + kMaxText);
  }
  const Frame baseFrame = linkFrame(*base);
  const Frame body = compose(baseFrame, collision->origin);
  urdf::Vector3 zAxis;
  zAxis.x = 0;
  zAxis.y = 0;
  zAxis.z = 1;
  if ((body.r * zAxis).z < 0.9999) {
    throw FormatError(source, "link 'base_link' collision cylinder", "is not upright (its axis must be vertical)");
  }
  robot.baseRadius = cylinder->radius;
  robot.bodyHeight = body.p.z + cylinder->length / 2;
  if (!(robot.bodyHeight > 0 && robot.bodyHeight <= kMaxRobotMetres)) {
    throw FormatError(source, "link 'base_link' collision cylinder",
                      "its top must be above the floor and at most " + kMaxText + " up");
  }

  const urdf::LinkConstSharedPtr camera = model->getLink("camera_link");
  if (!camera) {
    throw FormatError(source, "link 'camera_link'", "missing (its joint origin gives the camera height above the floor)");
  }
  robot.cameraHeight = linkFrame(*camera).p.z;
  if (!(robot.cameraHeight > 0 && robot.cameraHeight <= kMaxRobotMetres)) {
    throw FormatError(source, "link 'camera_link'", "the camera must be above the floor and at most " + kMaxText +
                                                         " up (z = " + std::to_string(robot.cameraHeight) + ")");
  }

  readJustaskElement(urdfText, source, robot);
  return robot;
}

Robot loadRobot(const std::string& urdfPath) { return parseRobotUrdf(readFile(urdfPath), urdfPath); }

Robot defaultRobot() {
  static const Robot robot = parseRobotUrdf(kDefaultUrdf, "<embedded default robot>");
  return robot;
}

const char* defaultRobotUrdf() { return kDefaultUrdf; }

}  // namespace justask::scene
