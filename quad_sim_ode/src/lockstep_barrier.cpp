#include "quad_sim_ode/lockstep_barrier.h"

#include <algorithm>
#include <cstdio>

namespace quad_sim_ode {

namespace {
constexpr double kEps = 1e-9;
}

void LockstepBarrier::produced(const std::string& stream, double mark) {
  Production& latest = produced_[stream];
  if (mark <= latest.mark) return;
  latest.mark = mark;
  latest.time = time_;
}

void LockstepBarrier::report(const LockstepReport& report) {
  for (const auto& [stream, mark] : report.produced) produced(stream, mark);
  Node& node = nodes_[report.node];
  if (node.dead) {
    node.dead = false;  // it reports again: it is waited for again
    node.owing_since = -1.0;
  }
  for (const auto& entry : report.consumed) {
    // A consumer owes only what is produced after it joined: messages published before its
    // subscription was connected never reach it.
    if (!node.baseline.count(entry.first)) {
      const auto p = produced_.find(entry.first);
      node.baseline[entry.first] = p == produced_.end() ? -1e300 : p->second.mark;
    }
  }
  node.last = report;
}

std::string LockstepBarrier::owes(const Node& node, double t, bool instant) const {
  const LockstepReport& r = node.last;
  if (r.next > 0.0 && r.next <= t + kEps && r.stamp < r.next - kEps) {
    char what[96];
    std::snprintf(what, sizeof what, "its instant %.4f s", r.next);
    return what;
  }
  for (const auto& [stream, mark] : r.consumed) {
    const auto p = produced_.find(stream);
    if (p == produced_.end()) continue;
    const double baseline = node.baseline.at(stream);
    const bool owed = p->second.mark > baseline + kEps && mark < p->second.mark - kEps;
    if (owed && (instant || t >= p->second.time + slack_ - kEps)) return stream;
  }
  return "";
}

bool LockstepBarrier::instantReached(double t) const {
  for (const auto& [name, node] : nodes_) {
    if (!node.dead && node.last.next > 0.0 && node.last.next <= t + kEps && node.last.stamp < node.last.next - kEps) {
      return true;
    }
  }
  return false;
}

std::string LockstepBarrier::blocking(double t, double t_next, double wall) {
  // Does the step reach an instant a reporter must run at (or one it is running)?
  const bool instant = instantReached(t_next);
  std::string who;
  for (auto& [name, node] : nodes_) {
    if (node.dead) continue;
    const std::string what = owes(node, t, instant);
    if (what.empty()) {
      node.owing_since = -1.0;
      continue;
    }
    if (node.owing_since < 0.0) node.owing_since = wall;
    if (wall - node.owing_since > dead_after_) {
      node.dead = true;
      newly_dead_.push_back(name);
      continue;
    }
    if (!who.empty()) who += ", ";
    who += name + " (" + what + ")";
  }
  return who;
}

std::string LockstepBarrier::missing(const std::vector<std::string>& expected) const {
  std::string who;
  for (const std::string& name : expected) {
    if (!known(name)) who += (who.empty() ? "" : ", ") + name;
  }
  return who;
}

std::vector<std::string> LockstepBarrier::newlyDead() {
  std::vector<std::string> dead;
  dead.swap(newly_dead_);
  return dead;
}

}  // namespace quad_sim_ode
