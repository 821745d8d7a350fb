// Globally adaptive quadrature over a list of break points: the panel with the largest error
// estimate is bisected until the summed estimate is below a tolerance relative to the integral
// (the QAG strategy of QUADPACK). Panels use Boost.Math's 20-point Gauss-Legendre rule; the error
// estimate is its difference from the 10-point rule, which overstates the 20-point rule's error by
// orders of magnitude on smooth integrands, so the tolerance is met with margin.
//
// Boost's own adaptive gauss_kronrod scales its tolerance to each top-level piece and, in 1.74,
// reports errors without the interval scale; on integrands that are nearly zero over a piece
// (tails of the studentized range) it recurses to full depth, hence this driver.
#pragma once

#include <boost/math/quadrature/gauss.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>
#include <stdexcept>

namespace hrcsim::stats::detail {

struct Panel {
  double a, b, value, error;
};

template <class F> Panel evaluate_panel(F& f, double a, double b) {
  using boost::math::quadrature::gauss;
  const double fine = gauss<double, 20>::integrate(f, a, b);
  const double coarse = gauss<double, 10>::integrate(f, a, b);
  return Panel{a, b, fine, std::abs(fine - coarse)};
}

/// Integrates f over [points.front(), points.back()], starting from the panels between
/// consecutive break points (which must be sorted). Throws std::runtime_error if the relative
/// tolerance is not met within `max_panels` panels.
template <class F, std::size_t max_panels = 400, class Points>
double integrate_adaptive(F f, const Points& points, double relative_tolerance) {
  std::array<Panel, max_panels> heap;
  std::size_t size = 0;
  auto by_error = [](const Panel& x, const Panel& y) { return x.error < y.error; };
  double value = 0, error = 0;
  for (auto it = std::begin(points); it != std::end(points) && std::next(it) != std::end(points);
       ++it) {
    if (!(*std::next(it) > *it))
      continue;
    heap[size] = evaluate_panel(f, *it, *std::next(it));
    value += heap[size].value;
    error += heap[size].error;
    ++size;
  }
  std::make_heap(heap.begin(), heap.begin() + size, by_error);
  while (error > relative_tolerance * std::abs(value)) {
    if (size + 1 >= max_panels)
      throw std::runtime_error("adaptive quadrature: tolerance not reached");
    std::pop_heap(heap.begin(), heap.begin() + size, by_error);
    const Panel worst = heap[--size];
    const double mid = 0.5 * (worst.a + worst.b);
    for (const Panel& half : {evaluate_panel(f, worst.a, mid), evaluate_panel(f, mid, worst.b)}) {
      heap[size++] = half;
      std::push_heap(heap.begin(), heap.begin() + size, by_error);
      value += half.value;
      error += half.error;
    }
    value -= worst.value;
    error -= worst.error;
    if (worst.b - worst.a < 1e-12 * (std::abs(worst.a) + std::abs(worst.b)))
      throw std::runtime_error("adaptive quadrature: panels below resolution");
  }
  // Re-add from scratch: the running sums carry the rounding of every update.
  double sum = 0;
  for (std::size_t i = 0; i < size; ++i)
    sum += heap[i].value;
  return sum;
}

} // namespace hrcsim::stats::detail
