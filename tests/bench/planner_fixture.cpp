// SPDX-License-Identifier: MIT
#include "tests/bench/planner_fixture.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

namespace strider::testing {
namespace {

struct Line {
  int number = 0;
  int indent = 0;
  std::string text;  // without indentation and comment, right-trimmed
};

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

class Doc {
 public:
  Doc(std::vector<Line> lines, std::string name) : lines_(std::move(lines)), name_(std::move(name)) {}

  [[noreturn]] void Fail(int line, const std::string& what) const {
    throw FixtureError(name_ + (line > 0 ? ":" + std::to_string(line) : "") + ": " + what);
  }

  double Number(const std::string& v, int line, const std::string& what) const {
    const std::string t = Trim(v);
    if (t == ".inf" || t == "+.inf") return std::numeric_limits<double>::infinity();
    if (t == "-.inf") return -std::numeric_limits<double>::infinity();
    if (t.empty()) Fail(line, what + ": missing number");
    char* end = nullptr;
    errno = 0;
    const double d = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0' || errno == ERANGE || std::isnan(d))
      Fail(line, what + ": not a finite number or .inf/-.inf: '" + t + "'");
    return d;
  }

  long long Integer(const std::string& v, int line, const std::string& what, long long lo, long long hi) const {
    const std::string t = Trim(v);
    char* end = nullptr;
    errno = 0;
    const long long i = std::strtoll(t.c_str(), &end, 10);
    if (t.empty() || end == t.c_str() || *end != '\0' || errno == ERANGE)
      Fail(line, what + ": not an integer: '" + t + "'");
    if (i < lo || i > hi)
      Fail(line, what + ": " + std::to_string(i) + " out of [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return i;
  }

  // "[a, b, c]" -> fields; exactly n of them.
  std::vector<std::string> Flow(const std::string& v, int line, const std::string& what, std::size_t n) const {
    const std::string t = Trim(v);
    if (t.size() < 2 || t.front() != '[' || t.back() != ']') Fail(line, what + ": expected [..., ...]");
    std::vector<std::string> f;
    std::stringstream ss(t.substr(1, t.size() - 2));
    std::string item;
    while (std::getline(ss, item, ',')) f.push_back(Trim(item));
    if (f.size() != n)
      Fail(line, what + ": " + std::to_string(f.size()) + " fields, expected " + std::to_string(n));
    return f;
  }

  // "{k: v, ...}" -> (key, value) pairs.
  std::vector<std::pair<std::string, std::string>> Map(const std::string& v, int line, const std::string& what) const {
    const std::string t = Trim(v);
    if (t.size() < 2 || t.front() != '{' || t.back() != '}') Fail(line, what + ": expected {key: value, ...}");
    std::vector<std::pair<std::string, std::string>> m;
    std::stringstream ss(t.substr(1, t.size() - 2));
    std::string item;
    while (std::getline(ss, item, ',')) {
      const auto c = item.find(':');
      if (c == std::string::npos) Fail(line, what + ": expected key: value in '" + Trim(item) + "'");
      m.emplace_back(Trim(item.substr(0, c)), Trim(item.substr(c + 1)));
    }
    return m;
  }

  PlannerFixture Parse() const {
    PlannerFixture fx;
    locomotion::PlannerRequest& rq = fx.request;
    rq.nominal = core::ContactPlan{};
    rq.obstacles = core::ObstacleSet{};
    bool version = false, id = false, walk_seq = false, t = false, nominal = false, obstacles = false;
    bool plan_seq = false, swing = false, plan_count = false, contacts = false;
    bool obs_t = false, obs_count = false, list = false;
    int n_contacts = 0, n_obstacles = 0, declared_contacts = -1, declared_obstacles = -1;
    enum class Section { kTop, kNominal, kContacts, kObstacles, kList } sec = Section::kTop;
    for (const Line& l : lines_) {
      if (l.indent == 0) sec = Section::kTop;
      else if (l.indent == 2 && (sec == Section::kContacts)) sec = Section::kNominal;
      else if (l.indent == 2 && (sec == Section::kList)) sec = Section::kObstacles;
      if (l.text.rfind("- ", 0) == 0) {
        if (sec == Section::kContacts) {
          if (n_contacts >= core::kMaxContacts)
            Fail(l.number, "more than " + std::to_string(core::kMaxContacts) + " contacts");
          const auto f = Flow(l.text.substr(2), l.number, "contact", 7);
          core::Contact& c = rq.nominal.contact[static_cast<std::size_t>(n_contacts++)];
          c.foot = static_cast<std::uint8_t>(Integer(f[0], l.number, "contact foot", 0, 1));
          c.p_WS = core::Vec3(Number(f[1], l.number, "contact x"), Number(f[2], l.number, "contact y"),
                              Number(f[3], l.number, "contact z"));
          if (!c.p_WS.allFinite()) Fail(l.number, "contact position must be finite");
          c.yaw = Number(f[4], l.number, "contact yaw");
          if (!std::isfinite(c.yaw)) Fail(l.number, "contact yaw must be finite");
          c.t_touchdown = Number(f[5], l.number, "contact t_touchdown");
          c.t_liftoff = Number(f[6], l.number, "contact t_liftoff");
          if (c.t_liftoff < c.t_touchdown) Fail(l.number, "contact t_liftoff before t_touchdown");
        } else if (sec == Section::kList) {
          if (n_obstacles >= core::kMaxObstacles)
            Fail(l.number, "more than " + std::to_string(core::kMaxObstacles) + " obstacles");
          const auto f = Flow(l.text.substr(2), l.number, "obstacle", 11);
          core::ObstacleState& b = rq.obstacles.obstacle[static_cast<std::size_t>(n_obstacles++)];
          b.id = static_cast<std::uint8_t>(Integer(f[0], l.number, "obstacle id", 0, 255));
          if (f[1] == "sphere") b.shape = core::ShapeType::kSphere;
          else if (f[1] == "cylinder") b.shape = core::ShapeType::kCylinder;
          else if (f[1] == "box") b.shape = core::ShapeType::kBox;
          else Fail(l.number, "obstacle shape: '" + f[1] + "' (sphere, cylinder or box)");
          double v[9];
          for (int k = 0; k < 9; ++k) {
            v[k] = Number(f[static_cast<std::size_t>(2 + k)], l.number, "obstacle field " + std::to_string(3 + k));
            if (!std::isfinite(v[k])) Fail(l.number, "obstacle fields must be finite");
          }
          b.p_WO = core::Vec3(v[0], v[1], v[2]);
          b.v_WO = core::Vec3(v[3], v[4], v[5]);
          b.size = core::Vec3(v[6], v[7], v[8]);
          if (b.size.x() <= 0.0) Fail(l.number, "obstacle size x must be positive");
        } else {
          Fail(l.number, "list item outside nominal.contacts / obstacles.list");
        }
        continue;
      }
      const auto c = l.text.find(':');
      if (c == std::string::npos) Fail(l.number, "expected 'key: value', got '" + l.text + "'");
      const std::string key = Trim(l.text.substr(0, c)), val = Trim(l.text.substr(c + 1));
      auto once = [&](bool* seen) {
        if (*seen) Fail(l.number, "duplicate key '" + key + "'");
        *seen = true;
      };
      if (l.indent == 0) {
        if (key == "planner_request") {
          once(&version);
          if (Integer(val, l.number, key, 0, 1000) != 1) Fail(l.number, "planner_request: unsupported version " + val);
        } else if (key == "id") {
          once(&id);
          rq.id = static_cast<std::uint64_t>(Integer(val, l.number, key, 0, std::numeric_limits<long long>::max()));
        } else if (key == "walk_seq") {
          once(&walk_seq);
          rq.walk_seq = static_cast<std::uint32_t>(Integer(val, l.number, key, 0, 4294967295LL));
        } else if (key == "t") {
          once(&t);
          rq.t = Number(val, l.number, key);
          if (!std::isfinite(rq.t)) Fail(l.number, "t must be finite");
        } else if (key == "solve") {
          once(&fx.has_solve);
          for (const auto& [k, v] : Map(val, l.number, key)) {
            if (k == "iterations") fx.solve.iterations = static_cast<int>(Integer(v, l.number, k, 0, 1 << 30));
            else if (k == "inner_iterations")
              fx.solve.inner_iterations = static_cast<int>(Integer(v, l.number, k, 0, 1 << 30));
            else if (k == "modelled_us") fx.solve.modelled_us = Number(v, l.number, k);
            else if (k == "wall_us") fx.solve.wall_us = Number(v, l.number, k);
            else if (k == "safe") fx.solve.safe = Integer(v, l.number, k, 0, 1) == 1;
            else Fail(l.number, "solve: unknown key '" + k + "'");
          }
        } else if (key == "nominal") {
          once(&nominal);
          if (!val.empty()) Fail(l.number, "nominal: expected a block");
          sec = Section::kNominal;
        } else if (key == "obstacles") {
          once(&obstacles);
          if (!val.empty()) Fail(l.number, "obstacles: expected a block");
          sec = Section::kObstacles;
        } else {
          Fail(l.number, "unknown key '" + key + "'");
        }
      } else if (l.indent == 2 && sec == Section::kNominal) {
        if (key == "seq") {
          once(&plan_seq);
          rq.nominal.seq = static_cast<std::uint32_t>(Integer(val, l.number, key, 0, 4294967295LL));
        } else if (key == "swing_height") {
          once(&swing);
          rq.nominal.swing_height = Number(val, l.number, key);
          if (!std::isfinite(rq.nominal.swing_height)) Fail(l.number, "swing_height must be finite");
        } else if (key == "count") {
          once(&plan_count);
          declared_contacts = static_cast<int>(Integer(val, l.number, "nominal.count", 0, core::kMaxContacts));
        } else if (key == "contacts") {
          once(&contacts);
          if (!val.empty()) Fail(l.number, "contacts: expected a list");
          sec = Section::kContacts;
        } else {
          Fail(l.number, "nominal: unknown key '" + key + "'");
        }
      } else if (l.indent == 2 && sec == Section::kObstacles) {
        if (key == "t") {
          once(&obs_t);
          rq.obstacles.t = Number(val, l.number, "obstacles.t");
          if (!std::isfinite(rq.obstacles.t)) Fail(l.number, "obstacles.t must be finite");
        } else if (key == "count") {
          once(&obs_count);
          declared_obstacles = static_cast<int>(Integer(val, l.number, "obstacles.count", 0, core::kMaxObstacles));
        } else if (key == "list") {
          once(&list);
          if (!val.empty()) Fail(l.number, "list: expected a list");
          sec = Section::kList;
        } else {
          Fail(l.number, "obstacles: unknown key '" + key + "'");
        }
      } else {
        Fail(l.number, "unexpected indentation or key '" + key + "'");
      }
    }
    const std::pair<bool, const char*> required[] = {
        {version, "planner_request"}, {id, "id"}, {walk_seq, "walk_seq"}, {t, "t"}, {nominal, "nominal"},
        {plan_seq, "nominal.seq"}, {swing, "nominal.swing_height"}, {plan_count, "nominal.count"},
        {contacts, "nominal.contacts"}, {obstacles, "obstacles"}, {obs_t, "obstacles.t"},
        {obs_count, "obstacles.count"}, {list, "obstacles.list"}};
    for (const auto& [seen, key] : required)
      if (!seen) Fail(lines_.empty() ? 0 : lines_.front().number, std::string("missing key '") + key + "'");
    if (declared_contacts != n_contacts)
      Fail(0, "nominal.count " + std::to_string(declared_contacts) + " but " + std::to_string(n_contacts) +
                  " contacts listed");
    if (declared_obstacles != n_obstacles)
      Fail(0, "obstacles.count " + std::to_string(declared_obstacles) + " but " + std::to_string(n_obstacles) +
                  " obstacles listed");
    rq.nominal.count = n_contacts;
    rq.obstacles.count = n_obstacles;
    return fx;
  }

 private:
  std::vector<Line> lines_;
  std::string name_;
};

}  // namespace

std::vector<PlannerFixture> ParsePlannerFixtures(const std::string& text, const std::string& name) {
  std::vector<PlannerFixture> out;
  std::vector<std::vector<Line>> docs(1);
  std::istringstream in(text);
  std::string raw;
  int number = 0;
  while (std::getline(in, raw)) {
    ++number;
    if (raw.find('\t') != std::string::npos) throw FixtureError(name + ":" + std::to_string(number) + ": tab");
    const auto hash = raw.find('#');
    const std::string body = hash == std::string::npos ? raw : raw.substr(0, hash);
    const std::string t = Trim(body);
    if (t.empty()) continue;
    if (t == "---" && body.find_first_not_of(' ') == 0) {
      if (!docs.back().empty()) docs.emplace_back();
      continue;
    }
    const int indent = static_cast<int>(body.find_first_not_of(' '));
    if (indent % 2 != 0)
      throw FixtureError(name + ":" + std::to_string(number) + ": indentation must be a multiple of 2");
    docs.back().push_back({number, indent, t});
  }
  if (docs.back().empty()) docs.pop_back();
  if (docs.empty()) throw FixtureError(name + ": no planner request in it");
  for (std::size_t k = 0; k < docs.size(); ++k) {
    const std::string dn = docs.size() > 1 ? name + "#" + std::to_string(k + 1) : name;
    PlannerFixture fx = Doc(docs[k], dn).Parse();
    fx.name = dn;
    out.push_back(std::move(fx));
  }
  return out;
}

std::vector<PlannerFixture> LoadPlannerFixtures(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw FixtureError(path + ": cannot read");
  std::stringstream ss;
  ss << f.rdbuf();
  return ParsePlannerFixtures(ss.str(), path);
}

std::vector<std::string> HardFixturePaths() {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(STRIDER_SOURCE_DIR) / "tests" / "bench" / "fixtures";
  std::vector<std::string> p;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("hard_", 0) == 0 && e.path().extension() == ".yaml") p.push_back(e.path().string());
  }
  if (ec) throw FixtureError(dir.string() + ": " + ec.message());
  std::sort(p.begin(), p.end());
  return p;
}

}  // namespace strider::testing
