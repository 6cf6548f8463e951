#include "quad_grasp_planner/model_ros_conversions.h"

#include <ros/param.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdlib>

namespace quad_grasp_planner {

namespace {

using XmlRpc::XmlRpcValue;

std::string joined(const std::string& ns, const std::string& key) {
  if (!key.empty() && key[0] == '/') return key;
  if (key.empty()) return ns;
  return (ns == "/" ? std::string() : ns) + "/" + key;
}

// A YAML scalar as the master would hold it: a quoted one is a string; otherwise an integer, a
// floating-point number, a boolean (true/false, as rosparam writes them) or a string, in that order.
XmlRpcValue scalarValue(const YAML::Node& node) {
  const std::string& s = node.Scalar();
  if (node.Tag() != "!" && !s.empty()) {
    char* end = nullptr;
    errno = 0;
    const long long i = std::strtoll(s.c_str(), &end, 10);
    if (*end == '\0' && errno == 0 && i >= INT32_MIN && i <= INT32_MAX) return XmlRpcValue(static_cast<int>(i));
    const double d = std::strtod(s.c_str(), &end);
    if (*end == '\0') return XmlRpcValue(d);
    if (s == ".inf" || s == ".Inf") return XmlRpcValue(HUGE_VAL);
    if (s == "-.inf" || s == "-.Inf") return XmlRpcValue(-HUGE_VAL);
    if (s == ".nan" || s == ".NaN") return XmlRpcValue(std::nan(""));
    if (s == "true" || s == "True") return XmlRpcValue(true);
    if (s == "false" || s == "False") return XmlRpcValue(false);
  }
  return XmlRpcValue(s);
}

XmlRpcValue toXmlRpc(const YAML::Node& node) {
  XmlRpcValue v;
  if (node.IsScalar()) return scalarValue(node);
  if (node.IsSequence()) {
    v.setSize(static_cast<int>(node.size()));
    for (size_t i = 0; i < node.size(); ++i) v[static_cast<int>(i)] = toXmlRpc(node[i]);
  } else if (node.IsMap()) {
    v.begin();  // makes it a struct, even an empty one (assertStruct)
    for (const auto& kv : node) v[kv.first.as<std::string>()] = toXmlRpc(kv.second);
  }
  return v;
}

bool toDouble(const XmlRpcValue& v, double* out) {
  if (v.getType() == XmlRpcValue::TypeDouble) {
    *out = static_cast<double>(const_cast<XmlRpcValue&>(v));
  } else if (v.getType() == XmlRpcValue::TypeInt) {
    *out = static_cast<int>(const_cast<XmlRpcValue&>(v));
  } else {
    return false;
  }
  return true;
}

}  // namespace

ParamSource::ParamSource(const ros::NodeHandle& nh) : nh_(nh) {}

ParamSource::ParamSource(std::shared_ptr<const XmlRpcValue> dump, std::shared_ptr<const std::vector<std::string>> names,
                         const std::string& ns)
    : dump_(std::move(dump)), names_(std::move(names)), ns_(ns.empty() ? "/" : ns) {}

std::string ParamSource::getNamespace() const { return nh_ ? nh_->getNamespace() : ns_; }

std::string ParamSource::resolveName(const std::string& key) const {
  return nh_ ? nh_->resolveName(key) : joined(ns_, key);
}

const XmlRpcValue* ParamSource::find(const std::string& key) const {
  const std::string name = resolveName(key);
  const XmlRpcValue* v = dump_.get();
  size_t begin = 1;
  while (v && begin < name.size()) {
    size_t end = name.find('/', begin);
    if (end == std::string::npos) end = name.size();
    const std::string part = name.substr(begin, end - begin);
    begin = end + 1;
    if (part.empty()) continue;
    if (v->getType() != XmlRpcValue::TypeStruct || !v->hasMember(part)) return nullptr;
    v = &(*v)[part];
  }
  return v;
}

bool ParamSource::hasParam(const std::string& key) const { return nh_ ? nh_->hasParam(key) : find(key) != nullptr; }

bool ParamSource::getParam(const std::string& key, XmlRpcValue& value) const {
  if (nh_) return nh_->getParam(key, value);
  const XmlRpcValue* v = find(key);
  if (!v) return false;
  value = *v;
  return true;
}

bool ParamSource::getParam(const std::string& key, double& value) const {
  if (nh_) return nh_->getParam(key, value);
  const XmlRpcValue* v = find(key);
  return v && toDouble(*v, &value);
}

bool ParamSource::getParam(const std::string& key, bool& value) const {
  if (nh_) return nh_->getParam(key, value);
  const XmlRpcValue* v = find(key);
  if (!v || v->getType() != XmlRpcValue::TypeBoolean) return false;
  value = static_cast<bool>(const_cast<XmlRpcValue&>(*v));
  return true;
}

bool ParamSource::getParam(const std::string& key, std::string& value) const {
  if (nh_) return nh_->getParam(key, value);
  const XmlRpcValue* v = find(key);
  if (!v || v->getType() != XmlRpcValue::TypeString) return false;
  value = static_cast<std::string>(const_cast<XmlRpcValue&>(*v));
  return true;
}

bool ParamSource::getParam(const std::string& key, std::vector<double>& value) const {
  if (nh_) return nh_->getParam(key, value);
  const XmlRpcValue* v = find(key);
  if (!v || v->getType() != XmlRpcValue::TypeArray) return false;
  std::vector<double> out(static_cast<size_t>(v->size()));
  for (int i = 0; i < v->size(); ++i) {
    if (!toDouble((*v)[i], &out[static_cast<size_t>(i)])) return false;
  }
  value = out;
  return true;
}

bool ParamSource::getParam(const std::string& key, std::vector<std::string>& value) const {
  if (nh_) return nh_->getParam(key, value);
  const XmlRpcValue* v = find(key);
  if (!v || v->getType() != XmlRpcValue::TypeArray) return false;
  std::vector<std::string> out;
  for (int i = 0; i < v->size(); ++i) {
    if ((*v)[i].getType() != XmlRpcValue::TypeString) return false;
    out.push_back(static_cast<std::string>(const_cast<XmlRpcValue&>((*v)[i])));
  }
  value = out;
  return true;
}

std::vector<std::string> ParamSource::names() const {
  if (!nh_) return *names_;
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  return names;
}

ParamSource ParamSource::at(const std::string& ns) const {
  if (nh_) return ParamSource(ros::NodeHandle(*nh_, ns));
  return ParamSource(dump_, names_, joined(ns_, ns));
}

std::optional<ParamSource> loadParamDump(const std::string& path, std::string* why) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    *why = "cannot read the parameter dump " + path + ": " + e.what();
    return std::nullopt;
  }
  if (!root.IsMap()) {
    *why = path + " is not a map of parameter names to values (roslaunch --dump-params prints one)";
    return std::nullopt;
  }
  auto tree = std::make_shared<XmlRpcValue>();
  tree->begin();
  auto names = std::make_shared<std::vector<std::string>>();
  for (const auto& kv : root) {
    const std::string name = kv.first.as<std::string>();
    if (name.empty() || name[0] != '/') {
      *why = path + ": '" + name + "' is not an absolute parameter name";
      return std::nullopt;
    }
    XmlRpcValue* node = tree.get();
    size_t begin = 1;
    while (true) {
      const size_t end = name.find('/', begin);
      const std::string part = name.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
      if (end == std::string::npos) {
        (*node)[part] = toXmlRpc(kv.second);
        break;
      }
      XmlRpcValue& child = (*node)[part];
      if (child.getType() != XmlRpcValue::TypeStruct) child.begin();
      node = &child;
      begin = end + 1;
    }
    names->push_back(name);
  }
  return ParamSource(tree, names, "/");
}

}  // namespace quad_grasp_planner
