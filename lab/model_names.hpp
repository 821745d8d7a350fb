// The work-cell model's names that the experiment layer uses unqualified: lab/ runs sim/'s model
// and speaks its vocabulary, while sim/ knows nothing of lab/.
#pragma once

#include "sim/error.hpp"
#include "sim/scenario.hpp"
#include "sim/study.hpp"
#include "sim/work_cell.hpp"

namespace hrcsim::lab {

using sim::HorizonError;
using sim::Model;
using sim::RoundResult;
using sim::Scenario;
using sim::ScenarioError;
using sim::StudyRunner;
using sim::SubjectProfile;
using sim::SubjectRound;
using sim::to_string;

} // namespace hrcsim::lab
