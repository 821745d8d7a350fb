#include "sim/fluency.hpp"

#include <algorithm>
#include <map>

namespace hrcsim::sim {

Fluency fluency_of(const RoundResult& r) {
  const double total = r.assembly_time;
  return {r.human_idle / total, r.robot_idle / total, r.concurrent_activity / total,
          r.functional_delay / total};
}

bool is_active(const std::string& actor, const std::string& state) {
  if (actor == "human")
    return state == "taking" || state == "attaching" || state == "cubes" || state == "cubes_slowed";
  return state == "delivering" || state == "handover" || state == "returning" ||
         state == "secondary";
}

namespace {

// Total overlap of two lists of disjoint intervals, each in time order.
double overlap(const std::vector<const Interval*>& a, const std::vector<const Interval*>& b) {
  double sum = 0;
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    sum += std::max(0.0, std::min(a[i]->end, b[j]->end) - std::max(a[i]->start, b[j]->start));
    (a[i]->end < b[j]->end ? i : j) += 1;
  }
  return sum;
}

} // namespace

Fluency fluency_of(const std::vector<Interval>& timeline) {
  double total = 0, human_idle = 0, robot_idle = 0;
  std::vector<const Interval*> human_active, robot_active, deliveries;
  std::map<int, double> cubes_end; // per cycle: when its last B cube was placed
  for (const Interval& iv : timeline) {
    total = std::max(total, iv.end);
    const bool human = iv.actor == "human";
    if (is_active(iv.actor, iv.state))
      (human ? human_active : robot_active).push_back(&iv);
    else
      (human ? human_idle : robot_idle) += iv.end - iv.start;
    if (!human && iv.state == "delivering")
      deliveries.push_back(&iv);
    if (human && (iv.state == "cubes" || iv.state == "cubes_slowed"))
      cubes_end[iv.cycle] = std::max(cubes_end[iv.cycle], iv.end);
  }
  const auto by_start = [](const Interval* x, const Interval* y) { return x->start < y->start; };
  for (auto* list : {&human_active, &robot_active, &deliveries})
    std::sort(list->begin(), list->end(), by_start);
  double delay = 0;
  for (std::size_t k = 0; k < deliveries.size(); ++k) {
    const double ready = k == 0 ? 0.0 : cubes_end.at(static_cast<int>(k));
    delay += deliveries[k]->end - ready;
  }
  return {human_idle / total, robot_idle / total, overlap(human_active, robot_active) / total,
          delay / total};
}

} // namespace hrcsim::sim
