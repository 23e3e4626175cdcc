#include "imu_board_driver/static_frames.h"

#include <cmath>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <tf2/LinearMath/Quaternion.h>

namespace imu_board {
namespace {

bool readTriple(XmlRpc::XmlRpcValue& v, double out[3]) {
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray || v.size() != 3) return false;
  for (int i = 0; i < 3; ++i) {
    if (v[i].getType() == XmlRpc::XmlRpcValue::TypeDouble) out[i] = static_cast<double>(v[i]);
    else if (v[i].getType() == XmlRpc::XmlRpcValue::TypeInt) out[i] = static_cast<int>(v[i]);
    else return false;
    if (!std::isfinite(out[i])) return false;
  }
  return true;
}

}  // namespace

bool StaticFrames::start(ros::NodeHandle pnh, std::string& error) {
  XmlRpc::XmlRpcValue list;
  if (!pnh.getParam("transforms", list) || list.getType() != XmlRpc::XmlRpcValue::TypeArray) {
    error = "~transforms must be a list of {parent, child, xyz, rpy}";
    return false;
  }
  std::vector<geometry_msgs::TransformStamped> transforms;
  for (int i = 0; i < list.size(); ++i) {
    XmlRpc::XmlRpcValue& t = list[i];
    double xyz[3] = {0, 0, 0}, rpy[3] = {0, 0, 0};
    if (t.getType() != XmlRpc::XmlRpcValue::TypeStruct || !t.hasMember("parent") ||
        !t.hasMember("child") || (t.hasMember("xyz") && !readTriple(t["xyz"], xyz)) ||
        (t.hasMember("rpy") && !readTriple(t["rpy"], rpy))) {
      error = "~transforms[" + std::to_string(i) +
              "]: needs parent, child (strings), xyz and rpy (3 finite numbers)";
      return false;
    }
    geometry_msgs::TransformStamped msg;
    msg.header.stamp = ros::Time::now();
    msg.header.frame_id = static_cast<std::string>(t["parent"]);
    msg.child_frame_id = static_cast<std::string>(t["child"]);
    msg.transform.translation.x = xyz[0];
    msg.transform.translation.y = xyz[1];
    msg.transform.translation.z = xyz[2];
    tf2::Quaternion q;
    q.setRPY(rpy[0], rpy[1], rpy[2]);
    msg.transform.rotation.x = q.x();
    msg.transform.rotation.y = q.y();
    msg.transform.rotation.z = q.z();
    msg.transform.rotation.w = q.w();
    transforms.push_back(msg);
  }
  // tf2_ros's broadcaster advertises /tf_static (latched) on a global handle.
  broadcaster_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
  broadcaster_->sendTransform(transforms);
  count_ = transforms.size();
  return true;
}

}  // namespace imu_board
