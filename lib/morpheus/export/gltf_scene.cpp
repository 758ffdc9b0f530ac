// flight.glb: the scene, the vehicle's node hierarchy and its animation (docs/export.md).
#include "morpheus/export/tinygltf.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "morpheus/export/export.hpp"
#include "morpheus/export/shapes.hpp"
#include "morpheus/io/output.hpp"
#include "morpheus/scenario/export_yaml.hpp"

namespace morpheus {

std::string armAlphaNode(int i) { return "arm" + std::to_string(i) + "_alpha"; }
std::string armBetaNode(int i) { return "arm" + std::to_string(i) + "_beta"; }
std::string rotorNode(int i, bool upper) { return "arm" + std::to_string(i) + (upper ? "_rotor_upper" : "_rotor_lower"); }
std::string environmentNode(const std::string& object) { return "env_" + object; }

Eigen::Vector3d originGridPoint(const Eigen::Vector3d& p_W) {
  return (p_W * kOriginGrid).array().round().matrix() / kOriginGrid;
}

namespace {

enum Material : int { kMatEnvironment, kMatBody, kMatOuter, kMatInner, kMatRotor, kMatTool, kMatCamera, kNumMaterials };

// A glTF model under construction: one buffer, appended to.
class Builder {
 public:
  Builder() {
    m_.asset.version = "2.0";
    m_.asset.generator = std::string("morpheus-sim ") + MORPHEUS_VERSION + " (tinygltf)";
    m_.buffers.emplace_back();
    m_.scenes.emplace_back();
    m_.defaultScene = 0;
  }
  tinygltf::Model& model() { return m_; }

  int view(const void* data, std::size_t bytes, int target) {
    auto& b = m_.buffers[0].data;
    while (b.size() % 4 != 0) b.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = b.size();
    v.byteLength = bytes;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    b.insert(b.end(), p, p + bytes);
    m_.bufferViews.push_back(v);
    return static_cast<int>(m_.bufferViews.size()) - 1;
  }

  // float32 data of `components` per element (VEC3, VEC4, SCALAR), with min/max when asked.
  int floats(const std::vector<float>& v, int components, int target, bool min_max) {
    tinygltf::Accessor a;
    a.bufferView = view(v.data(), v.size() * sizeof(float), target);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = v.size() / static_cast<std::size_t>(components);
    a.type = components == 1 ? TINYGLTF_TYPE_SCALAR : components == 3 ? TINYGLTF_TYPE_VEC3 : TINYGLTF_TYPE_VEC4;
    if (min_max) {
      a.minValues.assign(static_cast<std::size_t>(components), INFINITY);
      a.maxValues.assign(static_cast<std::size_t>(components), -INFINITY);
      for (std::size_t k = 0; k < v.size(); ++k) {
        const std::size_t c = k % static_cast<std::size_t>(components);
        a.minValues[c] = std::min(a.minValues[c], static_cast<double>(v[k]));
        a.maxValues[c] = std::max(a.maxValues[c], static_cast<double>(v[k]));
      }
    }
    m_.accessors.push_back(a);
    return static_cast<int>(m_.accessors.size()) - 1;
  }

  int indices(const TriangleMesh& mesh) {
    tinygltf::Accessor a;
    a.count = 3 * mesh.triangles.size();
    a.type = TINYGLTF_TYPE_SCALAR;
    if (mesh.vertices.size() <= 65535) {
      std::vector<std::uint16_t> ix;
      for (const auto& t : mesh.triangles) for (int c = 0; c < 3; ++c) ix.push_back(static_cast<std::uint16_t>(t[c]));
      a.bufferView = view(ix.data(), ix.size() * sizeof(std::uint16_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    } else {
      std::vector<std::uint32_t> ix;
      for (const auto& t : mesh.triangles) for (int c = 0; c < 3; ++c) ix.push_back(static_cast<std::uint32_t>(t[c]));
      a.bufferView = view(ix.data(), ix.size() * sizeof(std::uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    }
    m_.accessors.push_back(a);
    return static_cast<int>(m_.accessors.size()) - 1;
  }

  // A glTF mesh of one indexed triangle primitive; positions in the node's frame (z-up data).
  int mesh(const std::string& name, const TriangleMesh& tm, int material) {
    std::vector<float> pos, nor;
    const std::vector<Eigen::Vector3d> n = vertexNormals(tm);
    for (std::size_t k = 0; k < tm.vertices.size(); ++k) {
      for (int c = 0; c < 3; ++c) {
        pos.push_back(static_cast<float>(tm.vertices[k][c]));
        nor.push_back(static_cast<float>(n[k][c]));
      }
    }
    tinygltf::Primitive p;
    p.attributes["POSITION"] = floats(pos, 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    p.attributes["NORMAL"] = floats(nor, 3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    p.indices = indices(tm);
    p.material = this->material(material);
    p.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh m;
    m.name = name;
    m.primitives.push_back(p);
    m_.meshes.push_back(m);
    return static_cast<int>(m_.meshes.size()) - 1;
  }

  // A node (child of `parent`, or a scene root when parent < 0).
  int node(const std::string& name, int parent, int mesh = -1) {
    tinygltf::Node n;
    n.name = name;
    n.mesh = mesh;
    m_.nodes.push_back(n);
    const int id = static_cast<int>(m_.nodes.size()) - 1;
    if (parent < 0) m_.scenes[0].nodes.push_back(id);
    else m_.nodes[static_cast<std::size_t>(parent)].children.push_back(id);
    return id;
  }
  tinygltf::Node& at(int node) { return m_.nodes[static_cast<std::size_t>(node)]; }

  // The glTF material of `which`, created at its first use (no unused materials in the file).
  int material(int which) {
    int& id = materials_[static_cast<std::size_t>(which)];
    if (id >= 0) return id;
    struct Spec {
      const char* name;
      std::array<double, 4> rgba;
      bool double_sided;
      double metallic;
    };
    static const Spec specs[kNumMaterials] = {
        {"environment", {0.72, 0.72, 0.70, 1.0}, true, 0.0}, {"body", {0.15, 0.16, 0.18, 1.0}, false, 0.1},
        {"gimbal_outer", {0.90, 0.45, 0.10, 1.0}, false, 0.3}, {"gimbal_inner", {0.15, 0.45, 0.85, 1.0}, false, 0.3},
        {"rotor", {0.85, 0.85, 0.88, 1.0}, false, 0.0},        {"tool", {0.80, 0.12, 0.12, 1.0}, false, 0.2},
        {"camera", {0.05, 0.05, 0.05, 1.0}, false, 0.2}};
    const Spec& sp = specs[which];
    tinygltf::Material m;
    m.name = sp.name;
    m.pbrMetallicRoughness.baseColorFactor = {sp.rgba[0], sp.rgba[1], sp.rgba[2], sp.rgba[3]};
    m.pbrMetallicRoughness.metallicFactor = sp.metallic;
    m.pbrMetallicRoughness.roughnessFactor = 0.6;
    m.doubleSided = sp.double_sided;  // the environment: a duct is seen from inside and outside
    m_.materials.push_back(m);
    id = static_cast<int>(m_.materials.size()) - 1;
    return id;
  }

 private:
  tinygltf::Model m_;
  std::array<int, kNumMaterials> materials_ = {-1, -1, -1, -1, -1, -1, -1};
};

void setTranslation(tinygltf::Node& n, const Eigen::Vector3d& t) {
  if (!t.isZero(0.0)) n.translation = {t.x(), t.y(), t.z()};
}
void setRotation(tinygltf::Node& n, const Eigen::Quaterniond& q) {
  if (!q.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs(), 0.0)) n.rotation = {q.x(), q.y(), q.z(), q.w()};
}


// The half-size of a plane primitive's square: 10 m, or twice the flight's reach from the plane's
// origin if that is more.
double planeHalfSize(const Primitive& p, const std::vector<ExportSample>& samples) {
  double reach = 0.0;
  for (const auto& e : samples) {
    reach = std::max(reach, (Eigen::Vector3d(e.p_W[0], e.p_W[1], e.p_W[2]) - p.pose.position_W).norm());
  }
  return std::max(10.0, std::ceil(2.0 * reach));
}

void placeNode(tinygltf::Node& n, const Placement& pose) {
  setTranslation(n, pose.position_W);
  setRotation(n, pose.q_WO.normalized());
}

void addEnvironment(Builder& b, const Scenario& s, const std::vector<ExportSample>& samples, int root) {
  for (const auto& mp : s.world.meshes) {
    const int node = b.node(environmentNode(mp.name), root, b.mesh(mp.name, *mp.mesh, kMatEnvironment));
    placeNode(b.at(node), mp.pose);
    if (mp.scale != Eigen::Vector3d::Ones()) b.at(node).scale = {mp.scale.x(), mp.scale.y(), mp.scale.z()};
  }
  for (const auto& p : s.world.primitives) {
    const int mesh = b.mesh(p.name, primitiveMesh(p, planeHalfSize(p, samples)), kMatEnvironment);
    placeNode(b.at(b.node(environmentNode(p.name), root, mesh)), p.pose);
  }
}

// The vehicle's nodes; returns the body node. Node ids of the animated stages in `alpha`, `beta`,
// `rotors` (upper, lower per arm).
struct VehicleNodes {
  int origin = -1;
  int body = -1;
  std::array<int, 4> alpha{}, beta{};
  std::array<int, 8> rotors{};
};

// R_BC: the camera frame (x optical axis, z image up) in B.
Eigen::Matrix3d cameraRotation(const CameraParams& c) {
  const Eigen::Vector3d x = c.axis_B.normalized();
  const Eigen::Vector3d z = (c.up_B - c.up_B.dot(x) * x).normalized();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return R;
}

void addCamera(Builder& b, const Scenario& s, int body, int mesh) {
  const CameraParams& c = s.vehicle.camera;
  const int cam = b.node("camera", body, mesh);
  setTranslation(b.at(cam), c.p_BC);
  setRotation(b.at(cam), Eigen::Quaterniond(cameraRotation(c)));
  // A glTF camera looks along its -z with +y up: -z_view = x_C, +y_view = z_C.
  Eigen::Matrix3d R_CV;
  R_CV << Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(-1, 0, 0);
  const int view = b.node("camera_view", cam);
  setRotation(b.at(view), Eigen::Quaterniond(R_CV));
  tinygltf::Camera gc;
  gc.name = "camera";
  gc.type = "perspective";
  gc.perspective.yfov = c.vfov;
  gc.perspective.aspectRatio = std::tan(0.5 * c.hfov) / std::tan(0.5 * c.vfov);
  gc.perspective.znear = 0.01;
  gc.perspective.zfar = 1000.0;
  b.model().cameras.push_back(gc);
  b.at(view).camera = static_cast<int>(b.model().cameras.size()) - 1;
}

VehicleNodes addVehicle(Builder& b, const Scenario& s, int origin) {
  const auto& parts = s.output.export_parts;
  auto partMesh = [&](int part, int material) {
    return b.mesh(exportPartNames()[static_cast<std::size_t>(part)], *parts.at(static_cast<std::size_t>(part)), material);
  };
  VehicleNodes v;
  v.origin = origin;
  v.body = b.node("body", origin, partMesh(kExportBody, kMatBody));
  const int outer = partMesh(kExportGimbalOuter, kMatOuter), inner = partMesh(kExportGimbalInner, kMatInner);
  const int rotor = partMesh(kExportRotor, kMatRotor);
  for (int i = 0; i < 4; ++i) {
    v.alpha[i] = b.node(armAlphaNode(i + 1), v.body, outer);
    setTranslation(b.at(v.alpha[i]), s.vehicle.arm_positions[static_cast<std::size_t>(i)]);
    v.beta[i] = b.node(armBetaNode(i + 1), v.alpha[i], inner);
    for (int j = 0; j < 2; ++j) {
      v.rotors[2 * i + j] = b.node(rotorNode(i + 1, j == 0), v.beta[i], rotor);
      setTranslation(b.at(v.rotors[2 * i + j]), Eigen::Vector3d(0, 0, (j == 0 ? 1 : -1) * s.vehicle.shapes.rotor_offset));
    }
  }
  if (s.vehicle.tool.contact.enabled) b.node("tool", v.body, partMesh(kExportTool, kMatTool));
  if (s.vehicle.camera.enabled) addCamera(b, s, v.body, partMesh(kExportCamera, kMatCamera));
  return v;
}

// One channel: a sampler of `output` (an accessor) over `input`, driving node.path.
void channel(Builder& b, tinygltf::Animation& a, int input, const std::vector<float>& output, int components,
             int node, const char* path) {
  tinygltf::AnimationSampler sm;
  sm.input = input;
  sm.output = b.floats(output, components, -1, false);
  sm.interpolation = "LINEAR";
  a.samplers.push_back(sm);
  tinygltf::AnimationChannel ch;
  ch.sampler = static_cast<int>(a.samplers.size()) - 1;
  ch.target_node = node;
  ch.target_path = path;
  a.channels.push_back(ch);
}

void pushQuaternion(std::vector<float>& out, const Eigen::Quaterniond& q) {
  for (double c : {q.x(), q.y(), q.z(), q.w()}) out.push_back(static_cast<float>(c));
}

// The rotors' spin angles at the samples (trapezoidal integral of the speeds), upper +u_i,
// lower -u_i (dynamics.hpp), wrapped to [0, 4 pi) where the quaternion repeats.
std::vector<std::array<double, 8>> spinAngles(const std::vector<ExportSample>& samples) {
  std::vector<std::array<double, 8>> theta(samples.size());
  for (std::size_t n = 1; n < samples.size(); ++n) {
    const double dt = samples[n].t - samples[n - 1].t;
    for (int j = 0; j < 8; ++j) {
      const double sign = j % 2 == 0 ? 1.0 : -1.0;
      const double d = sign * 0.5 * dt * (samples[n].omega[j] + samples[n - 1].omega[j]);
      theta[n][j] = std::fmod(theta[n - 1][j] + d + 8.0 * M_PI, 4.0 * M_PI);
    }
  }
  return theta;
}

void addAnimation(Builder& b, const Scenario& s, const std::vector<ExportSample>& samples, const VehicleNodes& v) {
  if (samples.empty()) return;
  std::vector<float> times, coarse, trans, rot;
  std::array<std::vector<float>, 4> alpha, beta;
  Eigen::Quaterniond prev = Eigen::Quaterniond::Identity();
  for (const auto& e : samples) {
    times.push_back(static_cast<float>(e.t));
    const Eigen::Vector3d p(e.p_W[0], e.p_W[1], e.p_W[2]);
    const Eigen::Vector3d c = originGridPoint(p);  // exact in float32; p - c is exact in double
    for (int k = 0; k < 3; ++k) {
      coarse.push_back(static_cast<float>(c[k]));
      trans.push_back(static_cast<float>(p[k] - c[k]));
    }
    Eigen::Quaterniond q(e.q_WB[0], e.q_WB[1], e.q_WB[2], e.q_WB[3]);
    if (q.coeffs().dot(prev.coeffs()) < 0.0) q.coeffs() = -q.coeffs();  // continuous for interpolation
    prev = q;
    pushQuaternion(rot, q);
    for (int i = 0; i < 4; ++i) {
      pushQuaternion(alpha[i], Eigen::Quaterniond(Eigen::AngleAxisd(e.alpha[i], Eigen::Vector3d::UnitY())));
      pushQuaternion(beta[i], Eigen::Quaterniond(Eigen::AngleAxisd(e.beta[i], Eigen::Vector3d::UnitX())));
    }
  }
  tinygltf::Animation a;
  a.name = "flight";
  const int input = b.floats(times, 1, -1, true);
  // Both LINEAR: between keys their sum is the linear interpolant of p_W, as one channel's would be.
  channel(b, a, input, coarse, 3, v.origin, "translation");
  channel(b, a, input, trans, 3, v.body, "translation");
  channel(b, a, input, rot, 4, v.body, "rotation");
  for (int i = 0; i < 4; ++i) {
    channel(b, a, input, alpha[i], 4, v.alpha[i], "rotation");
    channel(b, a, input, beta[i], 4, v.beta[i], "rotation");
  }
  if (s.output.export_spin) {
    const auto theta = spinAngles(samples);
    for (int j = 0; j < 8; ++j) {
      std::vector<float> q;
      for (const auto& th : theta) pushQuaternion(q, Eigen::Quaterniond(Eigen::AngleAxisd(th[j], Eigen::Vector3d::UnitZ())));
      channel(b, a, input, q, 4, v.rotors[j], "rotation");
    }
  }
  b.model().animations.push_back(a);
}

}  // namespace

std::string flightGlb(const Scenario& s, const std::vector<ExportSample>& samples) {
  Builder b;
  // The one place z-up becomes y-up: (X, Y, Z) = (x, z, -y), column-major, exact.
  const int root = b.node("W_to_gltf", -1);
  b.at(root).matrix = {1, 0, 0, 0, 0, 0, -1, 0, 0, 1, 0, 0, 0, 0, 0, 1};
  addEnvironment(b, s, samples, root);
  const int origin = b.node("flight_origin", root);
  const VehicleNodes v = addVehicle(b, s, origin);
  if (!samples.empty()) {  // the vehicle at rest at the first sample, for a viewer without animation
    const ExportSample& e = samples.front();
    const Eigen::Vector3d p(e.p_W[0], e.p_W[1], e.p_W[2]);
    setTranslation(b.at(origin), originGridPoint(p));
    setTranslation(b.at(v.body), p - originGridPoint(p));
    setRotation(b.at(v.body), Eigen::Quaterniond(e.q_WB[0], e.q_WB[1], e.q_WB[2], e.q_WB[3]).normalized());
  }
  addAnimation(b, s, samples, v);
  b.model().buffers[0].data.resize((b.model().buffers[0].data.size() + 3) / 4 * 4, 0);
  tinygltf::TinyGLTF writer;
  std::ostringstream os;
  if (!writer.WriteGltfSceneToStream(&b.model(), os, false, true)) throw OutputError("flight.glb: tinygltf failed to write the scene");
  return os.str();
}

}  // namespace morpheus
