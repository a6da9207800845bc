#include "lamina/scene/field_table.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

namespace lamina::scene_detail {

void Context::fail(const std::string& pointer, const std::string& message, ErrorKind kind) const {
  std::string note;
  for (const auto& [written, text] : overridden)
    if (pointer == written || pointer.rfind(written + "/", 0) == 0)
      note = " (from --set " + text + ")";
  throw Error(kind, pointer.empty() ? source : source + ":" + pointer, message + note);
}

std::string child_pointer(const std::string& pointer, const std::string& key) {
  std::string escaped;
  for (char ch : key) {
    if (ch == '~')
      escaped += "~0";
    else if (ch == '/')
      escaped += "~1";
    else
      escaped += ch;
  }
  return pointer + "/" + escaped;
}

std::string child_pointer(const std::string& pointer, std::size_t index) {
  return pointer + "/" + std::to_string(index);
}

std::string describe_value(const json& value) {
  switch (value.type()) {
    case json::value_t::object:
      return value.empty() ? "{}" : "an object";
    case json::value_t::array: {
      std::string s = value.dump();
      return s.size() <= 60 ? s : "an array of " + std::to_string(value.size());
    }
    case json::value_t::null:
      return "null";
    case json::value_t::number_float:
      return format_number(value.get<double>());
    default: {
      std::string s = value.dump();
      if (s.size() <= 60) return s;
      // Cut before a UTF-8 continuation byte, never inside a character.
      std::size_t cut = 57;
      while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;
      return s.substr(0, cut) + "...";
    }
  }
}

std::string format_number(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "NaN" : (value > 0 ? "inf" : "-inf");
  // Whole numbers print as integers (1000000, not 1e+06), the rest in shortest form.
  if (std::nearbyint(value) == value && std::abs(value) < 1e15) {
    char whole[24];
    std::snprintf(whole, sizeof whole, "%.0f", value);
    return whole;
  }
  char buf[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, value);
    if (std::strtod(buf, nullptr) == value) break;
  }
  return buf;
}

bool Range::contains(double v) const {
  if (lo && (lo_open ? !(v > *lo) : !(v >= *lo))) return false;
  if (hi && (hi_open ? !(v < *hi) : !(v <= *hi))) return false;
  return true;
}

std::string Range::text() const {
  if (lo && hi) {
    if (*lo == *hi) return "= " + format_number(*lo);
    return std::string("in ") + (lo_open ? "(" : "[") + format_number(*lo) + ", " +
           format_number(*hi) + (hi_open ? ")" : "]");
  }
  if (lo) return (lo_open ? "> " : "≥ ") + format_number(*lo);
  if (hi) return (hi_open ? "< " : "≤ ") + format_number(*hi);
  return "";
}

Range any() { return {}; }
Range above(double lo) { return Range{lo, std::nullopt, true, false}; }
Range at_least(double lo) { return Range{lo, std::nullopt, false, false}; }
Range between(double lo, double hi, bool lo_open, bool hi_open) {
  return Range{lo, hi, lo_open, hi_open};
}

std::string expected_text(const std::string& noun, const Range& range) {
  if (range.lo && range.hi && *range.lo == *range.hi) return format_number(*range.lo);
  const std::string article = noun.find_first_of("aeiou") == 0 ? "an " : "a ";
  const std::string r = range.text();
  return article + noun + (r.empty() ? "" : " " + r);
}

namespace {

// The number in `v`, or fails naming what was expected.
double read_number(const json& v, const std::string& noun, const Range& range, const std::string& p,
                   const Context& ctx) {
  if (!v.is_number())
    ctx.fail(p, "got " + describe_value(v) + ", expected " + expected_text(noun, range));
  const double d = v.get<double>();
  if (!std::isfinite(d) || !range.contains(d))
    ctx.fail(p, "got " + describe_value(v) + ", expected " + expected_text(noun, range));
  return d;
}

template <int N>
Codec<Eigen::Matrix<double, N, 1>> vector_n(Range range) {
  Codec<Eigen::Matrix<double, N, 1>> c;
  const std::string shape = N == 2 ? "[x, y]" : "[x, y, z]";
  c.read = [range, shape](Eigen::Matrix<double, N, 1>& out, const json& v, const std::string& p,
                          const Context& ctx) {
    if (!v.is_array() || v.size() != N)
      ctx.fail(p, "got " + describe_value(v) + ", expected an array of " + std::to_string(N) +
                      " numbers " + shape);
    for (int i = 0; i < N; ++i)
      out[i] = read_number(v[static_cast<std::size_t>(i)], "number", range,
                           child_pointer(p, static_cast<std::size_t>(i)), ctx);
  };
  c.write = [](const Eigen::Matrix<double, N, 1>& x) {
    json a = json::array();
    for (int i = 0; i < N; ++i) a.push_back(x[i]);
    return a;
  };
  c.schema = {{"type", N == 2 ? "[number, number]" : "[number, number, number]"}};
  if (!range.text().empty()) c.schema["range"] = "each " + range.text();
  return c;
}

}  // namespace

Codec<double> number(Range range) {
  Codec<double> c;
  c.read = [range](double& out, const json& v, const std::string& p, const Context& ctx) {
    out = read_number(v, "number", range, p, ctx);
  };
  c.write = [](const double& d) { return json(d); };
  c.schema = {{"type", "number"}};
  if (!range.text().empty()) c.schema["range"] = range.text();
  return c;
}

Codec<int> integer(Range range) {
  Range limits = range;
  if (!limits.lo) limits.lo = std::numeric_limits<int>::min();
  if (!limits.hi) limits.hi = std::numeric_limits<int>::max();
  Codec<int> c;
  c.read = [range, limits](int& out, const json& v, const std::string& p, const Context& ctx) {
    const bool integral =
        v.is_number_integer() ||
        (v.is_number_float() && std::nearbyint(v.get<double>()) == v.get<double>());
    if (!integral || !limits.contains(v.get<double>()))
      ctx.fail(p, "got " + describe_value(v) + ", expected " + expected_text("integer", range));
    out = static_cast<int>(v.get<double>());
  };
  c.write = [](const int& i) { return json(i); };
  c.schema = {{"type", "integer"}};
  if (!range.text().empty()) c.schema["range"] = range.text();
  return c;
}

Codec<std::uint64_t> unsigned_integer() {
  Codec<std::uint64_t> c;
  c.read = [](std::uint64_t& out, const json& v, const std::string& p, const Context& ctx) {
    if (v.is_number_unsigned()) {
      out = v.get<std::uint64_t>();
      return;
    }
    if (v.is_number_integer() && v.get<std::int64_t>() >= 0) {
      out = static_cast<std::uint64_t>(v.get<std::int64_t>());
      return;
    }
    ctx.fail(p, "got " + describe_value(v) + ", expected an integer in [0, 2^64 - 1]");
  };
  c.write = [](const std::uint64_t& u) { return json(u); };
  c.schema = {{"type", "integer"}, {"range", "in [0, 2^64 - 1]"}};
  return c;
}

Codec<bool> boolean() {
  Codec<bool> c;
  c.read = [](bool& out, const json& v, const std::string& p, const Context& ctx) {
    if (!v.is_boolean()) ctx.fail(p, "got " + describe_value(v) + ", expected true or false");
    out = v.get<bool>();
  };
  c.write = [](const bool& b) { return json(b); };
  c.schema = {{"type", "boolean"}};
  return c;
}

Codec<std::string> text(const std::string& expected,
                        std::function<std::optional<std::string>(const std::string&)> check) {
  Codec<std::string> c;
  c.read = [expected, check](std::string& out, const json& v, const std::string& p,
                             const Context& ctx) {
    if (!v.is_string()) ctx.fail(p, "got " + describe_value(v) + ", expected " + expected);
    const std::string s = v.get<std::string>();
    if (check)
      if (auto why = check(s))
        ctx.fail(p, "got " + describe_value(v) + ", expected " + expected + " (" + *why + ")");
    out = s;
  };
  c.write = [](const std::string& s) { return json(s); };
  c.schema = {{"type", "string"}};
  return c;
}

Codec<std::string> file_path(const std::string& what) {
  Codec<std::string> c;
  c.read = [what](std::string& out, const json& v, const std::string& p, const Context& ctx) {
    if (!v.is_string() || v.get<std::string>().empty())
      ctx.fail(p, "got " + describe_value(v) + ", expected a path to " + what);
    std::filesystem::path path = v.get<std::string>();
    if (path.is_relative()) path = ctx.directory / path;
    path = std::filesystem::absolute(path).lexically_normal();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
      ctx.fail(
          p, "got " + describe_value(v) + ", but " + what + " " + path.string() + " does not exist",
          ErrorKind::MissingInput);
    out = path.string();
  };
  c.write = [](const std::string& s) { return json(s); };
  c.schema = {{"type", "string"}, {"range", "path to " + what + ", relative to the scene file"}};
  return c;
}

Codec<Vec2> vec2(Range range) { return vector_n<2>(range); }
Codec<Vec3> vec3(Range range) { return vector_n<3>(range); }

}  // namespace lamina::scene_detail
