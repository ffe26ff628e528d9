// Scenario player sections: `reference:` (speed profile, CSV table or drive
// cycle) and `load:` (torque profile, CSV table or the vehicle), plus the CSV
// reading they share. The config layer does the file I/O; core parses text.
#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "drivebench/config/config.hpp"
#include "drivebench/core/types.hpp"

namespace drivebench::config {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

// 1-based text line of each data row, counted the way parse_csv_table counts
// (blank and '#' lines skipped, the first other line is the header).
std::vector<std::size_t> data_row_lines(std::string_view text) {
  std::vector<std::size_t> lines;
  bool header = false;
  std::size_t pos = 0, line_no = 0;
  while (pos <= text.size()) {
    const auto eol = text.find('\n', pos);
    auto line = trim(text.substr(pos, eol == std::string_view::npos ? std::string_view::npos : eol - pos));
    pos = eol == std::string_view::npos ? text.size() + 1 : eol + 1;
    ++line_no;
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line = trim(line.substr(3));
    if (line.empty() || line.front() == '#') continue;
    if (!header) {
      header = true;
      continue;
    }
    lines.push_back(line_no);
  }
  return lines;
}

std::string csv_at(const CsvFile& f, std::size_t row) {
  return f.path + ":" + std::to_string(row < f.row_lines.size() ? f.row_lines[row] : 0) + ": ";
}

// Grade values are percent (rise/run x 100); +-100 % is already 45 degrees.
constexpr double kMaxGradePercent = 100.0;

core::RoadGrade parse_grade_node(const Node& n, const std::string& base, std::vector<std::string>* files) {
  core::RoadGrade g;
  const auto axis = n.choice("axis", "distance", {"distance", "time"});
  g.axis = axis == "distance" ? core::RoadGrade::Axis::Distance : core::RoadGrade::Axis::Time;
  // The vehicle files say `kind:` (like the core's ProfileSpec); scenario profiles say `type:`.
  if (n.has("kind") && n.has("type")) n.fail("kind", "give either kind or type, not both");
  const std::string kk = n.has("type") ? "type" : "kind";
  const auto kind = n.choice(kk, "constant", {"constant", "steps", "ramps", "table"});
  const Range r = Range::between(-kMaxGradePercent, kMaxGradePercent);
  auto& s = g.grade_percent;
  if (kind == "constant") {
    s.kind = core::ProfileSpec::Kind::Constant;
    s.value = n.number("value", 0.0, r);
  } else if (kind == "steps" || kind == "ramps") {
    s.kind = kind == "steps" ? core::ProfileSpec::Kind::Steps : core::ProfileSpec::Kind::Ramps;
    s.points = n.pairs("points");
    for (std::size_t i = 0; i < s.points.size(); ++i)
      if (std::abs(s.points[i].second) > kMaxGradePercent)
        n.fail("points[" + std::to_string(i) + "]", "grade must be within +-100 %");
  } else {
    const std::string xcol = n.string("x_column", axis == "distance" ? "distance_m" : "time_s");
    const std::string vcol = n.string("value_column", "grade_percent");
    const auto interp = n.choice("interpolation", "ramps", {"ramps", "steps"});
    const auto f = load_csv(n, "csv", base, {xcol, vcol}, xcol);
    if (files) files->push_back(f.path);
    const auto vi = f.table.column_index(vcol);
    for (std::size_t i = 0; i < f.table.rows.size(); ++i)
      if (std::abs(f.table.rows[i][vi]) > kMaxGradePercent) n.fail("csv", csv_at(f, i) + "grade must be within +-100 %");
    try {
      s = core::profile_from_table(f.table, xcol, vcol,
                                   interp == "steps" ? core::ProfileSpec::Kind::Steps : core::ProfileSpec::Kind::Ramps);
    } catch (const std::invalid_argument& e) {
      n.fail("csv", f.path + ": " + e.what());
    }
  }
  n.finish();
  return g;
}

// Checks the parameters and the grade together the way the core will.
void check_vehicle(const Node& n, const core::VehicleLoadConfig& c) {
  const auto errors = core::validate(c.vehicle);
  if (!errors.empty()) n.fail("", errors.front());
  try {
    core::VehicleLoad probe(c);
  } catch (const std::invalid_argument& e) {
    n.fail("", e.what());
  }
}

void parse_vehicle_options(const Node& n, core::VehicleLoadConfig& c) {
  c.emulate_inertia = n.boolean("emulate_inertia", c.emulate_inertia);
  c.motor_inertia = n.number("motor_inertia_kg_m2", c.motor_inertia, Range::non_negative());
  c.acceleration_filter_time_constant =
      n.number("acceleration_filter_time_constant_s", c.acceleration_filter_time_constant, Range::positive());
  c.vehicle.headwind = n.number("headwind_m_s", c.vehicle.headwind);
}

bool grade_is_flat(const core::RoadGrade& g) {
  if (g.grade_percent.kind == core::ProfileSpec::Kind::Constant) return g.grade_percent.value == 0.0;
  for (const auto& p : g.grade_percent.points)
    if (p.second != 0.0) return false;
  return true;
}

// Drive cycle under reference.drive_cycle; `vehicle` converts km/h to motor rad/s.
void parse_drive_cycle(const Node& n, const std::string& base, const core::MotorParameters& motor, ScenarioConfig& s) {
  auto& p = s.player;
  const bool named = n.has("name"), csv = n.has("csv");
  if (named == csv) n.fail("", "give exactly one of name (nedc | ece15 | eudc) or csv (a time/speed table)");
  core::DriveCycle cycle = core::DriveCycle::nedc();
  if (named) {
    const auto name = n.choice("name", "nedc", {"nedc", "ece15", "eudc"});
    cycle = name == "nedc" ? core::DriveCycle::nedc() : name == "ece15" ? core::DriveCycle::ece15() : core::DriveCycle::eudc();
  } else {
    const std::string tcol = n.string("time_column", "time_s");
    const std::string vcol = n.string("speed_column", "speed_kmh");
    const auto f = load_csv(n, "csv", base, {tcol, vcol}, tcol);
    s.data_files.push_back(f.path);
    const auto vi = f.table.column_index(vcol);
    for (std::size_t i = 0; i < f.table.rows.size(); ++i)
      if (!(f.table.rows[i][vi] >= 0.0)) n.fail("csv", csv_at(f, i) + "speed must be >= 0 km/h (a drive cycle runs forward)");
    try {
      cycle = core::DriveCycle::from_csv(std::filesystem::path(f.path).stem().string(), f.table, tcol, vcol);
    } catch (const std::invalid_argument& e) {
      n.fail("csv", f.path + ": " + e.what());
    }
  }
  const bool scaled = n.has("scale"), to_rated = n.boolean("scale_to_rated", false);
  if (scaled && to_rated) n.fail("scale", "give either scale or scale_to_rated, not both");
  if (scaled) cycle = cycle.scaled(n.number("scale", 1.0, Range::positive()));
  if (to_rated) cycle = cycle.scaled_to_motor_speed(p.vehicle.vehicle, motor.rated_speed);
  p.drive_cycle = std::make_shared<const core::DriveCycle>(cycle);
  p.drive_cycle_start = n.number("start", 0.0, Range::non_negative());
  // Motor rpm per second, like reference.speed_rpm.rate_limit.
  if (n.has("rate_limit")) p.speed_reference.rate_limit = core::kTwoPi / 60.0 * n.number("rate_limit", 0.0, Range::positive());
  p.speed_source = core::ScenarioPlayerConfig::SpeedSource::DriveCycle;
}

}  // namespace

CsvFile load_csv(const Node& n, const std::string& key, const std::string& base, const std::vector<std::string>& columns,
                 const std::string& ordered_column) {
  CsvFile f;
  f.path = resolve_path(base, n.required_string(key));
  std::string text;
  try {
    text = read_config_file(f.path);
  } catch (const ConfigError& e) {
    n.fail(key, std::string("CSV file ") + e.what());  // "CSV file /abs/x.csv: reason"
  }
  try {
    f.table = core::parse_csv_table(text, f.path, columns);
  } catch (const core::CsvError& e) {
    n.fail(key, e.what());  // "FILE.csv:LINE: reason"
  }
  if (f.table.rows.size() > kMaxListItems)
    n.fail(key, f.path + ": too many rows: " + std::to_string(f.table.rows.size()) + ", at most " + std::to_string(kMaxListItems));
  f.row_lines = data_row_lines(text);
  if (!ordered_column.empty()) {
    const auto c = f.table.column_index(ordered_column);
    for (std::size_t i = 1; i < f.table.rows.size(); ++i)
      if (!(f.table.rows[i][c] > f.table.rows[i - 1][c]))
        n.fail(key, csv_at(f, i) + "non-monotonic '" + ordered_column + "': values must be strictly increasing");
  }
  return f;
}

core::ProfileSpec parse_signal(const Node& n, double unit_scale, const std::string& base, std::vector<std::string>* files) {
  const auto type = n.choice("type", "constant", {"constant", "steps", "ramps", "sine", "table"});
  if (type != "table") return parse_profile(n, unit_scale);
  const std::string tcol = n.string("time_column", "time_s");
  const std::string vcol = n.required_string("value_column");
  const auto interp = n.choice("interpolation", "ramps", {"ramps", "steps"});
  const double scale = n.number("scale", 1.0);
  double rate = kInf;
  if (n.has("rate_limit")) rate = unit_scale * n.number("rate_limit", 0.0, Range::positive());
  const auto f = load_csv(n, "csv", base, {tcol, vcol}, tcol);
  if (files) files->push_back(f.path);
  core::ProfileSpec s;
  try {
    s = core::profile_from_table(f.table, tcol, vcol,
                                 interp == "steps" ? core::ProfileSpec::Kind::Steps : core::ProfileSpec::Kind::Ramps,
                                 unit_scale * scale, rate);
  } catch (const std::invalid_argument& e) {
    n.fail("csv", f.path + ": " + e.what());
  }
  n.finish();
  return s;
}

core::RoadGrade parse_grade(const Node& n, const std::string& base) { return parse_grade_node(n, base, nullptr); }

core::VehicleLoadConfig parse_vehicle(const Node& n, const std::string& base) {
  core::VehicleLoadConfig c;
  auto& p = c.vehicle;
  const Range pos = Range::positive(), nn = Range::non_negative();
  p.name = n.string("name", p.name);
  p.mass = n.required_number("mass_kg", pos);
  p.wheel_radius = n.required_number("wheel_radius_m", pos);
  p.rolling_resistance = n.required_number("rolling_resistance", nn);
  p.drag_coefficient = n.required_number("drag_coefficient", nn);
  p.frontal_area = n.required_number("frontal_area_m2", nn);
  p.air_density = n.number("air_density_kg_m3", p.air_density, nn);
  p.gear_ratio = n.required_number("gear_ratio", pos);
  p.drivetrain_efficiency = n.required_number("drivetrain_efficiency", {0.0, 1.0, true, false});
  p.gravity = n.number("gravity_m_s2", p.gravity, pos);
  p.rolling_speed_epsilon = n.number("rolling_speed_epsilon_m_s", p.rolling_speed_epsilon, pos);
  if (auto g = n.optional_child("grade")) c.grade = parse_grade(*g, base);
  parse_vehicle_options(n, c);
  n.finish();
  check_vehicle(n, c);
  return c;
}

core::VehicleLoadConfig load_vehicle(const std::string& path) {
  const Node root = Node::load_file(path);
  auto c = parse_vehicle(root.child("vehicle"), directory_of(path));
  root.finish();
  return c;
}

void parse_player(const Node& root, const std::string& base, ScenarioConfig& s) {
  auto& p = s.player;
  const std::string& scenario = root.file();
  std::optional<Node> vehicle_node;

  const bool dyno = s.plant.mechanics.imposed_speed;
  bool speed = false;
  if (auto load = root.optional_child("load")) {
    const bool torque = load->has("torque"), vehicle = load->has("vehicle");
    speed = load->has("speed_rpm");
    if (torque && vehicle) load->fail("vehicle", "give either load.torque or load.vehicle, not both");
    // Dynamometer: the load generator demands the shaft speed; the load torque
    // is then whatever holds it there, so a torque demand would be ignored.
    if (speed && !dyno)
      load->fail("speed_rpm", "a speed demand drives a dynamometer: it needs plant.mechanics.imposed_speed: true");
    if (speed && (torque || vehicle))
      load->fail("speed_rpm", std::string("give load.speed_rpm (dynamometer) or load.") + (torque ? "torque" : "vehicle") +
                                  ", not both (an imposed speed leaves the load torque to the dynamometer)");
    if (speed) {
      p.load_speed = parse_signal(load->child("speed_rpm"), core::kTwoPi / 60.0, base, &s.data_files);
      p.dynamometer = true;
    }
    if (torque) p.load_torque = parse_signal(load->child("torque"), 1.0, base, &s.data_files);
    if (vehicle) {
      const Node v = load->child("vehicle");
      s.vehicle_file = resolve_path(base, v.required_string("file"));
      try {
        p.vehicle = load_vehicle(s.vehicle_file);
      } catch (const ConfigError& e) {
        throw ConfigError(std::string(e.what()) + " (vehicle file named by " + scenario + ": " + v.key_path("file") + ")");
      }
      s.data_files.push_back(s.vehicle_file);
      if (auto g = v.optional_child("grade")) p.vehicle.grade = parse_grade_node(*g, base, &s.data_files);
      parse_vehicle_options(v, p.vehicle);
      p.inertia_from_reference = v.boolean("inertia_from_reference", false);
      v.finish();
      check_vehicle(v, p.vehicle);
      p.load_source = core::ScenarioPlayerConfig::LoadSource::Vehicle;
      // A powder brake only opposes rotation and takes |command|: a load that
      // can turn negative (inertia emulation while braking, downhill) would
      // brake instead of drive. The flat-road, no-inertia vehicle load is >= 0
      // going forward, so the thesis' brake bench stays possible.
      if (s.plant.load.kind == core::LoadModelConfig::Kind::PowderBrake && (p.vehicle.emulate_inertia || !grade_is_flat(p.vehicle.grade)))
        v.fail("", "a vehicle load with emulate_inertia or a road grade can be negative: it needs plant.load.model: ideal "
                   "(the powder brake can only oppose rotation)");
      vehicle_node.emplace(v);
    }
    load->finish();
  }
  if (dyno && !speed)
    root.fail("load.speed_rpm", "missing: plant.mechanics.imposed_speed: true needs the dynamometer's speed profile (rpm, like reference.speed_rpm)");

  const auto ref = root.optional_child("reference");
  if (!ref) root.fail("reference", "missing required section (reference.speed_rpm or reference.drive_cycle)");
  const bool profile = ref->has("speed_rpm"), cycle = ref->has("drive_cycle");
  if (profile == cycle) ref->fail("", "give exactly one of speed_rpm (a profile) or drive_cycle");
  if (profile) {
    p.speed_reference = parse_signal(ref->child("speed_rpm"), core::kTwoPi / 60.0, base, &s.data_files);
  } else {
    const Node dc = ref->child("drive_cycle");
    if (dc.has("vehicle")) {
      // The player holds one vehicle, used for the km/h -> rad/s conversion and as the load.
      if (vehicle_node) dc.fail("vehicle", "the vehicle is already given by load.vehicle.file; give it once");
      s.vehicle_file = resolve_path(base, dc.required_string("vehicle"));
      try {
        p.vehicle = load_vehicle(s.vehicle_file);
      } catch (const ConfigError& e) {
        throw ConfigError(std::string(e.what()) + " (vehicle file named by " + scenario + ": " + dc.key_path("vehicle") + ")");
      }
      s.data_files.push_back(s.vehicle_file);
    }
    parse_drive_cycle(dc, base, s.plant.motor, s);
    dc.finish();
  }
  if (p.inertia_from_reference && p.speed_source != core::ScenarioPlayerConfig::SpeedSource::DriveCycle)
    vehicle_node->fail("inertia_from_reference", "needs reference.drive_cycle (the acceleration comes from the cycle)");
  if (p.inertia_from_reference && !p.vehicle.emulate_inertia)
    vehicle_node->fail("inertia_from_reference", "has no effect without emulate_inertia: true");
  ref->finish();
  // Final check by the core itself (profiles, cycle, vehicle), so that `sim` cannot fail later.
  try {
    core::ScenarioPlayer probe(p);
  } catch (const std::invalid_argument& e) {
    ref->fail("", std::string("scenario player refuses the configuration: ") + e.what());
  }
}

}  // namespace drivebench::config
