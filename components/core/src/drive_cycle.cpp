#include "drivebench/core/drive_cycle.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "drivebench/core/csv_table.hpp"
#include "drivebench/core/vehicle.hpp"

namespace drivebench::core {

namespace {
std::string at_segment(const std::string& name, std::size_t i) {
  return "drive cycle '" + name + "' segment " + std::to_string(i) + ": ";
}
}  // namespace

DriveCycle::DriveCycle(std::string name, std::vector<std::pair<double, double>> knots)
    : name_(std::move(name)), knots_(std::move(knots)) {
  if (knots_.size() < 2) throw std::invalid_argument("drive cycle '" + name_ + "' needs at least two points");
  cumulative_.resize(knots_.size());
  cumulative_[0] = 0.0;
  for (std::size_t i = 1; i < knots_.size(); ++i) {
    const auto& [t0, v0] = knots_[i - 1];
    const auto& [t1, v1] = knots_[i];
    if (!(t1 > t0))
      throw std::invalid_argument("drive cycle '" + name_ + "' point " + std::to_string(i) +
                                  ": times must be strictly increasing");
    if (!(v1 >= 0.0) || !std::isfinite(v1) || !(v0 >= 0.0))
      throw std::invalid_argument("drive cycle '" + name_ + "' point " + std::to_string(i) +
                                  ": speed must be finite and >= 0");
    cumulative_[i] = cumulative_[i - 1] + 0.5 * (v0 + v1) * (t1 - t0);  // exact for a linear piece
  }
}

DriveCycle DriveCycle::from_segments(std::string name, const std::vector<DriveCycleSegment>& segments) {
  if (segments.empty()) throw std::invalid_argument("drive cycle '" + name + "' has no segments");
  std::vector<std::pair<double, double>> k;
  k.reserve(segments.size() + 1);
  double t = 0.0;
  k.emplace_back(0.0, kmh_to_m_s(segments.front().v_start_kmh));
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const auto& s = segments[i];
    if (!(s.duration > 0.0) || !std::isfinite(s.duration))
      throw std::invalid_argument(at_segment(name, i) + "duration must be > 0");
    if (!(s.v_start_kmh >= 0.0) || !(s.v_end_kmh >= 0.0))
      throw std::invalid_argument(at_segment(name, i) + "speeds must be >= 0");
    if (i > 0 && std::abs(s.v_start_kmh - segments[i - 1].v_end_kmh) > 1e-9)
      throw std::invalid_argument(at_segment(name, i) + "starts at " + std::to_string(s.v_start_kmh) +
                                  " km/h but the previous segment ended at " +
                                  std::to_string(segments[i - 1].v_end_kmh) + " km/h");
    t += s.duration;
    k.emplace_back(t, kmh_to_m_s(s.v_end_kmh));
  }
  return DriveCycle(std::move(name), std::move(k));
}

DriveCycle DriveCycle::from_table(std::string name, const std::vector<std::pair<double, double>>& points_kmh) {
  std::vector<std::pair<double, double>> k;
  k.reserve(points_kmh.size());
  for (const auto& [t, v] : points_kmh) k.emplace_back(t, kmh_to_m_s(v));
  return DriveCycle(std::move(name), std::move(k));
}

DriveCycle DriveCycle::from_csv(std::string name, const CsvTable& table, const std::string& time_column,
                                const std::string& speed_column) {
  std::vector<double> t, v;
  try {
    t = table.column(time_column);
    v = table.column(speed_column);
  } catch (const std::out_of_range& e) {
    throw std::invalid_argument("drive cycle '" + name + "': " + e.what());
  }
  std::vector<std::pair<double, double>> p;
  p.reserve(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) p.emplace_back(t[i], v[i]);
  return from_table(std::move(name), p);
}

// Segment lists copied from THESIS-NOTES.md ("NEDC ... exact segment list").
const std::vector<DriveCycleSegment>& DriveCycle::ece15_segments() {
  static const std::vector<DriveCycleSegment> s = {
      {11, 0, 0},  {4, 0, 15},   {8, 15, 15},  {2, 15, 10},  {3, 10, 0},   {21, 0, 0},  {5, 0, 15},
      {2, 15, 15}, {5, 15, 32},  {24, 32, 32}, {8, 32, 10},  {3, 10, 0},   {21, 0, 0},  {5, 0, 15},
      {2, 15, 15}, {9, 15, 35},  {2, 35, 35},  {8, 35, 50},  {12, 50, 50}, {8, 50, 35}, {13, 35, 35},
      {2, 35, 32}, {7, 32, 10},  {3, 10, 0},   {7, 0, 0}};
  return s;
}

const std::vector<DriveCycleSegment>& DriveCycle::eudc_segments() {
  static const std::vector<DriveCycleSegment> s = {
      {20, 0, 0},    {5, 0, 15},    {2, 15, 15},   {9, 15, 35},    {2, 35, 35},    {8, 35, 50},
      {2, 50, 50},   {13, 50, 70},  {50, 70, 70},  {8, 70, 50},    {69, 50, 50},   {13, 50, 70},
      {50, 70, 70},  {35, 70, 100}, {30, 100, 100}, {20, 100, 120}, {10, 120, 120}, {16, 120, 80},
      {8, 80, 50},   {10, 50, 0},   {20, 0, 0}};
  return s;
}

DriveCycle DriveCycle::ece15() { return from_segments("ECE-15", ece15_segments()); }
DriveCycle DriveCycle::eudc() { return from_segments("EUDC", eudc_segments()); }

DriveCycle DriveCycle::nedc() {
  std::vector<DriveCycleSegment> s;
  for (int i = 0; i < 4; ++i) s.insert(s.end(), ece15_segments().begin(), ece15_segments().end());
  s.insert(s.end(), eudc_segments().begin(), eudc_segments().end());
  return from_segments("NEDC", s);
}

std::size_t DriveCycle::piece(double t) const {
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t, [](double x, const auto& k) { return x < k.first; });
  const auto i = static_cast<std::size_t>(it - knots_.begin());
  return std::clamp<std::size_t>(i, 1, knots_.size() - 1) - 1;
}

double DriveCycle::speed(double t) const {
  if (t <= knots_.front().first) return knots_.front().second;
  if (t >= knots_.back().first) return knots_.back().second;
  const auto i = piece(t);
  const auto& [t0, v0] = knots_[i];
  const auto& [t1, v1] = knots_[i + 1];
  return v0 + (v1 - v0) * (t - t0) / (t1 - t0);
}

double DriveCycle::acceleration(double t) const {
  if (t < knots_.front().first || t >= knots_.back().first) return 0.0;
  const auto i = piece(t);
  return (knots_[i + 1].second - knots_[i].second) / (knots_[i + 1].first - knots_[i].first);
}

double DriveCycle::distance_at(double t) const {
  if (t <= knots_.front().first) return 0.0;
  if (t >= knots_.back().first) return cumulative_.back() + knots_.back().second * (t - knots_.back().first);
  const auto i = piece(t);
  return cumulative_[i] + 0.5 * (knots_[i].second + speed(t)) * (t - knots_[i].first);
}

double DriveCycle::mean_running_speed() const {
  const double moving = duration() - idle_time();
  return moving > 0.0 ? distance() / moving : 0.0;
}

double DriveCycle::max_speed() const {
  double m = 0.0;
  for (const auto& k : knots_) m = std::max(m, k.second);
  return m;
}

double DriveCycle::idle_time() const {
  double idle = 0.0;
  for (std::size_t i = 1; i < knots_.size(); ++i)
    if (knots_[i - 1].second == 0.0 && knots_[i].second == 0.0) idle += knots_[i].first - knots_[i - 1].first;
  return idle;
}

DriveCycle DriveCycle::scaled(double factor) const {
  if (!(factor > 0.0) || !std::isfinite(factor))
    throw std::invalid_argument("drive cycle '" + name_ + "': scale factor must be finite and > 0");
  auto k = knots_;
  for (auto& p : k) p.second *= factor;
  return DriveCycle(name_, std::move(k));
}

DriveCycle DriveCycle::scaled_to_max_speed(double v_max) const {
  const double m = max_speed();
  if (!(m > 0.0)) throw std::invalid_argument("drive cycle '" + name_ + "' never moves: cannot scale to a max speed");
  return scaled(v_max / m);
}

DriveCycle DriveCycle::scaled_to_motor_speed(const VehicleParameters& vehicle, double omega_max) const {
  return scaled_to_max_speed(vehicle_speed_from_motor(vehicle, omega_max));
}

}  // namespace drivebench::core
