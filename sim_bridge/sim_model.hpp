/*
 * sim_model.hpp - the HyQ rigid-body model as the simulator needs it, read
 * from the URDF (no robot number is typed in the code).
 *
 * Links joined by fixed joints are fused into one rigid body (the 1e-6 kg
 * base_link / *_foot dummies and the 0.018 kg trunk_imu: tiny bodies make ODE
 * unstable, and the dummies' inertia tensor is not even positive definite).
 * Result: body 0 = trunk, body 1 + j = child of hinge j, with j in the project
 * joint order LF, RF, LH, RH x HAA, HFE, KFE.
 *
 * Every body frame is the frame of its principal URDF link (trunk, or the
 * child link of the hinge); mass properties are expressed in that frame.
 */
#ifndef HYQ_SIM_MODEL_HPP
#define HYQ_SIM_MODEL_HPP

#include <Eigen/Geometry>
#include <string>

namespace hyqsim {

constexpr int kJoints = 12;
constexpr int kLegs = 4;
constexpr int kBodies = 1 + kJoints;

struct BodyDesc {
    std::string link;           /* principal URDF link */
    double mass = 0.0;          /* fused mass [kg] */
    Eigen::Vector3d com = Eigen::Vector3d::Zero();      /* CoM in the body frame */
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  /* about the CoM, body axes */
};

struct JointDesc {
    std::string name;
    int parent = 0;             /* body index */
    int child = 0;              /* body index (= 1 + joint index) */
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity(); /* child frame in parent body frame at q = 0 */
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          /* in the child frame */
    double lower = 0, upper = 0, effort = 0, velocity = 0, damping = 0;
};

/* A collision primitive the URDF gives, attached to a body. */
struct ShapeDesc {
    int body = -1;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity(); /* in the body frame */
    double radius = 0.0;
    double length = 0.0;        /* cylinders only; axis = local z */
};

struct RobotModel {
    BodyDesc bodies[kBodies];
    JointDesc joints[kJoints];
    ShapeDesc foot[kLegs];      /* sphere of the *_foot link, per leg */
    ShapeDesc shank[kLegs];     /* cylinder of the lower leg (radius 0 if absent) */
    double total_mass = 0.0;    /* sum of every URDF link mass */
};

/* Reads the URDF file.  Returns false with a one-line reason in err. */
bool load_robot_model(const std::string &urdf_path, RobotModel &model, std::string &err);
/* The same from URDF text; urdf_path only names it in messages. */
bool parse_robot_model(const std::string &text, const std::string &urdf_path, RobotModel &model, std::string &err);

/* Forward kinematics of the body frames: trunk frame pose and joint angles in,
 * world pose of every body frame out. */
void body_frames(const RobotModel &model, const Eigen::Isometry3d &trunk,
                 const double q[kJoints], Eigen::Isometry3d out[kBodies]);

} // namespace hyqsim

#endif
