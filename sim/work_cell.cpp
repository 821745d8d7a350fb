#include "sim/work_cell_impl.hpp"

namespace hrcsim::sim {

template class BasicWorkCell<SmallEventQueue>;
template class BasicWorkCell<Simulation>;

} // namespace hrcsim::sim
