#include <crease/frame.hpp>

namespace crease {

const Frame::Slot& Frame::slot(const std::string& key, PortType expected) const {
  auto it = slots_.find(key);
  if (it == slots_.end()) throw StageError("frame has no slot '" + key + "'");
  if (it->second.type != expected)
    throw StageError("frame slot '" + key + "' holds a " + port_type_name(it->second.type) +
                     ", not a " + port_type_name(expected));
  return it->second;
}

std::optional<PortType> Frame::type_of(const std::string& key) const {
  auto it = slots_.find(key);
  if (it == slots_.end()) return std::nullopt;
  return it->second.type;
}

std::vector<std::string> Frame::keys() const {
  std::vector<std::string> k;
  for (const auto& [name, s] : slots_) k.push_back(name);
  return k;
}

void StageContext::end_frame(const std::string& status, const std::string& reason) {
  frame_.ended = true;
  frame_.status = status;
  frame_.reason = reason;
  frame_.ended_by = binding_.stage_id;
}

void StageContext::look_again(const Eigen::Isometry3d& X_SN, const std::string& reason) {
  end_frame("look_again", reason);
  frame_.look_request = X_SN;
}

void StageContext::end_frame_or_look_again(const std::string& status, const std::string& reason, const Eigen::Isometry3d& X_SN) {
  end_frame(status, reason);
  frame_.look_request = X_SN;
}

std::string StageContext::debug_path(const std::string& file) const {
  return debug_dir_ + "/" + binding_.stage_id + "_" + file;
}

const std::string& StageContext::input_key(const std::string& port, PortType t, bool optional) const {
  auto it = binding_.inputs.find(port);
  if (it == binding_.inputs.end())
    throw StageError("stage '" + binding_.stage_id + "' (" + binding_.plugin +
                     ") reads undeclared input port '" + port + "'");
  if (it->second.type != t)
    throw StageError("stage '" + binding_.stage_id + "' reads input '" + port + "' as " +
                     port_type_name(t) + " but declared it " + port_type_name(it->second.type));
  if (it->second.key.empty() && !optional)
    throw StageError("stage '" + binding_.stage_id + "': input '" + port + "' is not connected");
  return it->second.key;
}

const std::string& StageContext::output_key(const std::string& port, PortType t) const {
  auto it = binding_.outputs.find(port);
  if (it == binding_.outputs.end())
    throw StageError("stage '" + binding_.stage_id + "' (" + binding_.plugin +
                     ") writes undeclared output port '" + port + "'");
  if (it->second.type != t)
    throw StageError("stage '" + binding_.stage_id + "' writes output '" + port + "' as " +
                     port_type_name(t) + " but declared it " + port_type_name(it->second.type));
  return it->second.key;
}

}  // namespace crease
