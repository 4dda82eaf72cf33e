#include "brickkit/sim_world.hpp"

#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "brickkit/charuco_board.hpp"
#include "brickkit/errors.hpp"
#include "brickkit/panda.hpp"
#include "brickkit/paths.hpp"

namespace brickkit {

namespace {

// MuJoCo reports warnings through one global callback; compiles are serialised around it.
std::mutex g_compile_mutex;
std::vector<std::string>* g_warnings = nullptr;
void CollectWarning(const char* msg) {
  if (g_warnings != nullptr) g_warnings->emplace_back(msg);
}

int RequireId(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw BackendError("scene model has no " + name);
  return id;
}

}  // namespace

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  ThrowUnless(static_cast<bool>(in), path + ": cannot read file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

ModelPtr CompileMjcf(const std::string& name, const std::string& xml,
                     const std::vector<std::pair<std::string, std::string>>& files,
                     std::vector<std::string>* warnings) {
  auto vfs = std::make_unique<mjVFS>();  // about 2 MB: never on the stack
  mj_defaultVFS(vfs.get());
  auto add = [&](const std::string& file, const std::string& text) {
    if (mj_makeEmptyFileVFS(vfs.get(), file.c_str(), static_cast<int>(text.size())) != 0)
      throw BackendError(name + ": cannot add " + file + " to MuJoCo's VFS");
    const int i = mj_findFileVFS(vfs.get(), file.c_str());
    std::memcpy(vfs->filedata[i], text.data(), text.size());
  };
  add(name, xml);
  for (const auto& [file, text] : files) add(file, text);

  char error[1024] = "";
  mjModel* m = nullptr;
  std::vector<std::string> collected;
  {
    std::lock_guard<std::mutex> lock(g_compile_mutex);
    g_warnings = &collected;
    auto* previous = mju_user_warning;
    mju_user_warning = CollectWarning;
    m = mj_loadXML(name.c_str(), vfs.get(), error, sizeof(error));
    mju_user_warning = previous;
    g_warnings = nullptr;
  }
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw BackendError(name + ": MuJoCo could not compile the model: " + error);
  if (error[0] != '\0') collected.emplace_back(error);
  if (warnings != nullptr) *warnings = collected;
  return ModelPtr(m);
}

SimWorld::SimWorld(World world) : world_(std::move(world)) {
  mjcf_ = WorldToMjcf(world_);
  std::vector<std::pair<std::string, std::string>> files = {
      {"panda.xml", ReadTextFile(ProjectPath(world_.scene.robot.model))}};
  if (!world_.scene.calibration.board.empty()) {
    // The board as printed, at 0.25 mm a pixel, as a PNG texture.
    std::vector<unsigned char> png;
    cv::imencode(".png", DrawBoard(LoadBoardSpec(world_.scene.calibration.board), 4000), png);
    files.emplace_back(kBoardTextureFile, std::string(png.begin(), png.end()));
  }
  model_ = CompileMjcf("scene.xml", mjcf_, files, &warnings_);
  data_ = mj_makeData(model_.get());
  const mjModel* m = model_.get();

  for (const PlacedBrick& b : world_.bricks) {
    const std::string name = "brick_" + std::to_string(b.id);
    brick_body_.push_back(RequireId(m, mjOBJ_BODY, name));
    const int joint = RequireId(m, mjOBJ_JOINT, name);
    brick_qpos_.push_back(m->jnt_qposadr[joint]);
    brick_dof_.push_back(m->jnt_dofadr[joint]);
    dropped_.push_back(!b.staged());
  }
  for (const PlacedDistractor& d : world_.distractors)
    distractor_body_.push_back(RequireId(m, mjOBJ_BODY, "distractor_" + std::to_string(d.id)));
  for (int i = 0; i < 7; ++i) {
    const std::string j = "panda_joint" + std::to_string(i + 1);
    arm_qpos_[i] = m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, j)];
    arm_actuator_[i] = RequireId(m, mjOBJ_ACTUATOR, "actuator" + std::to_string(i + 1));
  }
  gripper_actuator_ = RequireId(m, mjOBJ_ACTUATOR, "gripper");
  for (int i = 0; i < 2; ++i)
    finger_qpos_[i] =
        m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, "panda_finger_joint" + std::to_string(i + 1))];
  camera_id_ = RequireId(m, mjOBJ_CAMERA, "overhead");
  if (!world_.scene.calibration.board.empty())
    board_mocap_ = m->body_mocapid[RequireId(m, mjOBJ_BODY, "calibration_board")];

  std::array<double, 7> q;
  const std::vector<double>& posture = world_.scene.robot.q;
  for (int i = 0; i < 7; ++i) q[i] = posture.empty() ? panda::kHomeQ[i] : posture[i];
  for (int i = 0; i < 7; ++i) data_->qpos[arm_qpos_[i]] = q[i];
  for (int i = 0; i < 2; ++i) data_->qpos[finger_qpos_[i]] = panda::kHomeFinger;
  SetArmTarget(q);
  SetGripperTarget(2 * panda::kHomeFinger);
  mj_forward(m, data_);
}

SimWorld::~SimWorld() {
  if (data_ != nullptr) mj_deleteData(data_);
}

void SimWorld::SetArmTarget(const std::array<double, 7>& q) {
  for (int i = 0; i < 7; ++i) data_->ctrl[arm_actuator_[i]] = q[i];
}

void SimWorld::SetGripperTarget(double width) { data_->ctrl[gripper_actuator_] = width; }

void SimWorld::Settle() {
  const int steps = static_cast<int>(std::lround(world_.scene.settle_s / model_->opt.timestep));
  for (int i = 0; i < steps; ++i) mj_step(model_.get(), data_);
  data_->time = 0;
  mj_forward(model_.get(), data_);
}

void SimWorld::Step(int n) {
  for (int i = 0; i < n; ++i) {
    ApplyDueDrops();
    mj_step(model_.get(), data_);
  }
}

void SimWorld::ApplyDueDrops() {
  if (world_.forearm && !forearm_gone_ && data_->time >= world_.forearm->leave_time_s) {
    // The person pulls the forearm back, out of the cell.
    const int body = mj_name2id(model_.get(), mjOBJ_BODY, "forearm");
    const int mocap = model_->body_mocapid[body];
    data_->mocap_pos[3 * mocap + 1] += 2.0;
    forearm_gone_ = true;
  }
  for (size_t i = 0; i < world_.bricks.size(); ++i) {
    const PlacedBrick& b = world_.bricks[i];
    if (dropped_[i] || data_->time < b.drop_time_s) continue;
    // A person lets go of the brick 4 cm above the table.
    mjtNum* q = data_->qpos + brick_qpos_[i];
    q[0] = b.drop_xy.x();
    q[1] = b.drop_xy.y();
    q[2] = 0.5 * b.size.height + 0.04;
    q[3] = std::cos(0.5 * b.yaw);
    q[4] = q[5] = 0;
    q[6] = std::sin(0.5 * b.yaw);
    for (int k = 0; k < 6; ++k) data_->qvel[brick_dof_[i] + k] = 0;
    dropped_[i] = true;
  }
}

void SimWorld::SetBoardPose(const Eigen::Isometry3d& X_BF) {
  if (board_mocap_ < 0) throw BackendError("the scene has no calibration board");
  const Eigen::Quaterniond q(X_BF.linear());
  for (int i = 0; i < 3; ++i) data_->mocap_pos[3 * board_mocap_ + i] = X_BF.translation()[i];
  const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int i = 0; i < 4; ++i) data_->mocap_quat[4 * board_mocap_ + i] = wxyz[i];
  mj_forward(model_.get(), data_);
}

Eigen::Isometry3d SimWorld::PlaceArm(const std::array<double, 7>& q) {
  for (int i = 0; i < 7; ++i) {
    data_->qpos[arm_qpos_[i]] = q[i];
    data_->qvel[model_->jnt_dofadr[model_->actuator_trnid[2 * arm_actuator_[i]]]] = 0;
  }
  SetArmTarget(q);
  mj_forward(model_.get(), data_);
  const int site = mj_name2id(model_.get(), mjOBJ_SITE, "tcp");
  if (site < 0) throw BackendError("the arm model has no tcp site");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 9; ++i) X.linear()(i / 3, i % 3) = data_->site_xmat[9 * site + i];
  X.translation() = Eigen::Map<const Eigen::Vector3d>(data_->site_xpos + 3 * site);
  return X;
}

bool SimWorld::dropped(int id) const { return dropped_[id]; }

void SimWorld::MoveBrick(int id, const Eigen::Vector3d& position, double yaw, double roll) {
  mjtNum* q = data_->qpos + brick_qpos_[id];
  q[0] = position.x();
  q[1] = position.y();
  q[2] = position.z();
  // The brick's long side is its body's x axis: yaw about B's z, then roll about that x.
  const Eigen::Quaterniond turn = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  q[3] = turn.w(), q[4] = turn.x(), q[5] = turn.y(), q[6] = turn.z();
  for (int k = 0; k < 6; ++k) data_->qvel[brick_dof_[id] + k] = 0;
  mj_forward(model_.get(), data_);
}

SimWorld::BrickState SimWorld::brick(int id) const {
  const int body = brick_body_[id];
  BrickState s;
  s.pose = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = data_->xmat[9 * body + 3 * r + c];
  s.pose.linear() = R;
  s.pose.translation() = Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * body);
  const mjtNum* v = data_->qvel + brick_dof_[id];
  s.velocity = Eigen::Vector3d(v[0], v[1], v[2]);
  s.angular = Eigen::Vector3d(v[3], v[4], v[5]);
  return s;
}

CameraModel SimWorld::camera() const {
  // The compiled camera, turned into the optical convention (MuJoCo's looks along -z, y up).
  Eigen::Matrix3d R_mj;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R_mj(r, c) = data_->cam_xmat[9 * camera_id_ + 3 * r + c];
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.linear() << R_mj.col(0), -R_mj.col(1), -R_mj.col(2);
  X_BC.translation() = Eigen::Map<const Eigen::Vector3d>(data_->cam_xpos + 3 * camera_id_);
  return CameraModel::FromFovy(world_.scene.camera.width, world_.scene.camera.height,
                               model_->cam_fovy[camera_id_], X_BC);
}

}  // namespace brickkit
