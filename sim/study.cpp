#include "sim/study.hpp"

#include <cmath>

namespace hrcsim::sim {

SubjectProfile draw_subject(const Scenario& s, std::uint64_t replication, int subject) {
  Rng rng = make_stream(s.study.seed, replication, static_cast<std::uint64_t>(subject), 0);
  SubjectProfile p;
  p.subject = subject;
  p.speed_factor = draw_lognormal(rng, 1.0, s.population.subject_cv);
  p.order = s.study.models;
  if (s.study.order == ModelOrder::latin) {
    // Row (subject - 1) mod k of the cyclic Latin square: over every k subjects in turn, each model
    // comes once in each position. The draws below are skipped, and the cube times have streams
    // of their own, so the subjects' speeds and cube times are those of the random order.
    const std::size_t k = p.order.size(), row = static_cast<std::size_t>(subject - 1) % k;
    for (std::size_t j = 0; j < k; ++j)
      p.order[j] = s.study.models[(row + j) % k];
    return p;
  }
  // Fisher-Yates with a portable index draw: every order is equally likely ("each time a
  // different algorithm was selected randomly", paper section II.B).
  for (int i = static_cast<int>(p.order.size()) - 1; i > 0; --i)
    std::swap(p.order[static_cast<std::size_t>(i)],
              p.order[static_cast<std::size_t>(draw_index(rng, i + 1))]);
  return p;
}

void draw_cube_times(const Scenario& s, const SubjectProfile& profile, std::uint64_t replication,
                     int round, std::vector<double>& out) {
  Rng rng = make_stream(s.study.seed, replication, static_cast<std::uint64_t>(profile.subject),
                        static_cast<std::uint64_t>(round));
  const int cycles = s.task.cycles;
  const int cubes = s.task.cubes_per_cycle;
  out.resize(static_cast<std::size_t>(cycles * cubes));
  LogNormal(s.population.cube_median_s, s.population.cube_cv).fill(rng, out);
  for (int c = 0; c < cycles; ++c) {
    double factor = profile.speed_factor;
    if (s.population.learning_exponent > 0) {
      const double practice = 1.0 + (round - 1) * cycles + c;
      factor *= std::pow(practice, -s.population.learning_exponent);
    }
    for (int b = 0; b < cubes; ++b)
      out[static_cast<std::size_t>(c * cubes + b)] *= factor;
  }
}

StudyRunner::StudyRunner(const Scenario& scenario) : scenario_(scenario), cell_(scenario) {
  for (Model m : {Model::timing, Model::sensor, Model::adaptive})
    policies_.push_back(make_policy(m, scenario));
}

void StudyRunner::run(std::uint64_t replication, const Sink& sink) {
  for (int subject = 1; subject <= scenario_.study.subjects; ++subject)
    run_subject(replication, subject, sink);
}

void StudyRunner::run_subject(std::uint64_t replication, int subject, const Sink& sink) {
  const SubjectProfile profile = draw_subject(scenario_, replication, subject);
  for (std::size_t r = 0; r < profile.order.size(); ++r) {
    const int round = static_cast<int>(r) + 1;
    const Model model = profile.order[r];
    draw_cube_times(scenario_, profile, replication, round, cube_times_);
    if (trace_)
      trace_->begin_round(subject, round, model);
    const RoundResult& result =
        cell_.run_round(*policies_[static_cast<std::size_t>(model)], cube_times_, trace_);
    sink(SubjectRound{profile, round, model, result});
  }
}

} // namespace hrcsim::sim
