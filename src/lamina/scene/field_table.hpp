#pragma once
/// The machinery behind the scene's field table. A Codec<T> knows how one C++ value maps to
/// JSON: it reads and validates it (naming the JSON pointer of a bad value), writes it back,
/// and describes itself for the reference (type, range, nested fields). An ObjectSpec<S>
/// lists the fields of a struct, each bound to a member; defaults are the members of a
/// default-constructed S, so parsing, defaults, validation and the schema all come from the
/// same list and cannot drift apart.
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "lamina/core/error.hpp"
#include "lamina/core/types.hpp"

namespace lamina::scene_detail {

using nlohmann::json;

/// Where a scene comes from: used to name errors and to resolve relative paths.
struct Context {
  std::string source;               ///< the file name errors start with
  std::filesystem::path directory;  ///< relative paths resolve against it
  /// JSON pointers written by `--set`, with the override text, so errors can say so.
  std::vector<std::pair<std::string, std::string>> overridden;

  /// Throws Error(kind, "SOURCE:POINTER", message), noting the `--set` that wrote the value.
  [[noreturn]] void fail(const std::string& pointer, const std::string& message,
                         ErrorKind kind = ErrorKind::InvalidScene) const;
};

/// `pointer` extended by one object key, escaped as RFC 6901 asks (~ ⇒ ~0, / ⇒ ~1).
std::string child_pointer(const std::string& pointer, const std::string& key);
/// `pointer` extended by one array index.
std::string child_pointer(const std::string& pointer, std::size_t index);

/// A short rendering of a JSON value for messages: `-3`, `"abc"`, `an object`, ….
std::string describe_value(const json& value);
/// The shortest decimal text that reads back as `value`.
std::string format_number(double value);

/// A closed, open or half-open interval of allowed numbers; unbounded sides are empty.
struct Range {
  std::optional<double> lo, hi;
  bool lo_open = false, hi_open = false;
  bool contains(double v) const;
  /// "> 0", "≥ 1", "in [0, 0.5)", or "" when unbounded.
  std::string text() const;
};
Range any();
Range above(double lo);     ///< (lo, ∞)
Range at_least(double lo);  ///< [lo, ∞)
/// [lo, hi] with either side optionally open.
Range between(double lo, double hi, bool lo_open = false, bool hi_open = false);

/// "a number > 0", "an integer in [1, 10]": what a message says was expected.
std::string expected_text(const std::string& noun, const Range& range);

/// How a T is read from, written to and described in JSON.
template <class T>
struct Codec {
  /// Validates `value` (at `pointer`) and stores it into `out`, which holds the default.
  std::function<void(T& out, const json& value, const std::string& pointer, const Context&)> read;
  /// The JSON form; null means "leave the key out".
  std::function<json(const T&)> write;
  /// {"type": …, "range": …, and "fields" / "items" / "values" for nested values}.
  json schema;
};

/// One key of an object, bound to a part of the struct S it fills.
template <class S>
struct Field {
  std::string key;
  json schema;  ///< the codec's schema plus key, unit, doc, default, required, when
  std::function<void(S&, const json&, const std::string&, const Context&)> read;
  std::function<json(const S&)> write;
  /// When set, the key is allowed (and written) only if this holds once the object is read.
  std::function<bool(const S&)> applies;

  /// The key must be present.
  Field required() && {
    schema["required"] = true;
    schema.erase("default");
    return std::move(*this);
  }
  /// The key is only meaningful when `pred` holds; `text` says when, for messages and docs
  /// (empty when the key's own presence decides, as for one key of an exclusive group).
  Field when(std::function<bool(const S&)> pred, const std::string& text) && {
    applies = std::move(pred);
    if (!text.empty()) schema["when"] = text;
    return std::move(*this);
  }
  /// Replaces the default shown in the reference by a sentence (for computed defaults).
  Field default_note(const std::string& text) && {
    schema.erase("default");
    schema["default_note"] = text;
    return std::move(*this);
  }
};

/// The fields of a struct S, as one JSON object.
template <class S>
struct ObjectSpec {
  std::string name;  ///< what the object is, in messages ("material", "handle")
  std::string doc;
  std::vector<Field<S>> fields;
  /// Groups of keys of which exactly one must be present (sheet outline | size).
  std::vector<std::vector<std::string>> one_of;
  /// Runs after every present key was read, before `applies` is checked: sets the
  /// discriminators that follow from which keys were given.
  std::function<void(S&, const json&)> finish;
  /// When it holds, the whole object is written as absent (an unset camera or texture).
  std::function<bool(const S&)> omit;
};

// ---- field constructors ----------------------------------------------------------------

/// A field bound through `get`, a callable returning a reference to the T inside an S
/// (generic in constness, e.g. `[](auto& s) -> auto& { return s.x; }`).
template <class S, class T, class Get>
Field<S> field_at(const std::string& key, Get get, Codec<T> codec, const std::string& unit,
                  const std::string& doc) {
  Field<S> f;
  f.key = key;
  f.schema = codec.schema;
  f.schema["key"] = key;
  if (!unit.empty()) f.schema["unit"] = unit;
  f.schema["doc"] = doc;
  const S defaults{};
  const json def = codec.write(get(defaults));
  if (!def.is_null()) f.schema["default"] = def;
  f.read = [get, read = codec.read](S& s, const json& v, const std::string& p, const Context& c) {
    read(get(s), v, p, c);
  };
  f.write = [get, write = codec.write](const S& s) { return write(get(s)); };
  return f;
}

/// A field bound to a data member of S.
template <class S, class T>
Field<S> field(const std::string& key, T S::*member, Codec<T> codec, const std::string& unit,
               const std::string& doc) {
  return field_at<S, T>(
      key, [member](auto& s) -> auto& { return s.*member; }, std::move(codec), unit, doc);
}

// ---- leaf codecs -------------------------------------------------------------------------

/// A finite number in `range`.
Codec<double> number(Range range = any());
/// An integer in `range` (an integral number such as 1e3 is accepted too).
Codec<int> integer(Range range = any());
/// A non-negative integer up to 2⁶⁴ − 1.
Codec<std::uint64_t> unsigned_integer();
Codec<bool> boolean();
/// A string; `check` returns an explanation when the text is not acceptable.
Codec<std::string> text(const std::string& expected,
                        std::function<std::optional<std::string>(const std::string&)> check = {});
/// A file path, relative to the scene's folder; stored absolute. Missing ⇒ MissingInput.
Codec<std::string> file_path(const std::string& what);
/// [x, y] or [x, y, z]: each component a finite number in `range`.
Codec<Vec2> vec2(Range range = any());
Codec<Vec3> vec3(Range range = any());

/// One of a fixed set of strings, each standing for a value of E.
template <class E>
Codec<E> choice(std::vector<std::pair<std::string, E>> options) {
  std::string names;
  json list = json::array();
  for (const auto& [name, value] : options) {
    names += (names.empty() ? "" : " | ") + ("\"" + name + "\"");
    list.push_back(name);
  }
  Codec<E> c;
  c.read = [options, names](E& out, const json& v, const std::string& p, const Context& ctx) {
    if (v.is_string())
      for (const auto& [name, value] : options)
        if (v.get<std::string>() == name) {
          out = value;
          return;
        }
    ctx.fail(p, "got " + describe_value(v) + ", expected one of " + names);
  };
  c.write = [options](const E& e) {
    for (const auto& [name, value] : options)
      if (value == e) return json(name);
    return json();
  };
  c.schema = {{"type", "string"}, {"choices", list}};
  return c;
}

// ---- combinators -------------------------------------------------------------------------

/// A codec with an extra rule applied after reading (it may also normalise the value);
/// `rule_text` is added to the reference's range column.
template <class T>
Codec<T> checked(Codec<T> codec, const std::string& rule_text,
                 std::function<void(T&, const json&, const std::string&, const Context&)> rule) {
  Codec<T> c = codec;
  c.read = [read = codec.read, rule](T& out, const json& v, const std::string& p,
                                     const Context& ctx) {
    read(out, v, p, ctx);
    rule(out, v, p, ctx);
  };
  const std::string old = c.schema.value("range", std::string());
  c.schema["range"] = old.empty() ? rule_text : old + "; " + rule_text;
  return c;
}

/// A JSON array of U with at least `min_size` elements.
template <class U>
Codec<std::vector<U>> list(Codec<U> item, std::size_t min_size = 0) {
  Codec<std::vector<U>> c;
  c.read = [item, min_size](std::vector<U>& out, const json& v, const std::string& p,
                            const Context& ctx) {
    if (!v.is_array()) ctx.fail(p, "got " + describe_value(v) + ", expected an array");
    if (v.size() < min_size)
      ctx.fail(p, "got " + std::to_string(v.size()) + " elements, expected at least " +
                      std::to_string(min_size));
    out.clear();
    for (std::size_t i = 0; i < v.size(); ++i) {
      U u{};
      item.read(u, v[i], child_pointer(p, i), ctx);
      out.push_back(std::move(u));
    }
  };
  c.write = [item](const std::vector<U>& values) {
    json a = json::array();
    for (const U& u : values) a.push_back(item.write(u));
    return a;
  };
  c.schema = {{"type", "array"}, {"items", item.schema}};
  if (min_size > 0) c.schema["min_items"] = min_size;
  return c;
}

/// A JSON object NAME → U; `named` tells each value its name.
template <class U>
Codec<std::map<std::string, U>> map_of(Codec<U> value, std::size_t min_size,
                                       std::function<void(U&, const std::string&)> named) {
  Codec<std::map<std::string, U>> c;
  c.read = [value, min_size, named](std::map<std::string, U>& out, const json& v,
                                    const std::string& p, const Context& ctx) {
    if (!v.is_object())
      ctx.fail(p, "got " + describe_value(v) + ", expected an object of NAME: value");
    if (v.size() < min_size)
      ctx.fail(p, "got " + std::to_string(v.size()) + " entries, expected at least " +
                      std::to_string(min_size));
    out.clear();
    for (const auto& [name, item] : v.items()) {
      if (name.empty()) ctx.fail(child_pointer(p, name), "got an empty name, expected a name");
      U u{};
      if (named) named(u, name);
      value.read(u, item, child_pointer(p, name), ctx);
      out.emplace(name, std::move(u));
    }
  };
  c.write = [value](const std::map<std::string, U>& values) {
    json o = json::object();
    for (const auto& [name, u] : values) o[name] = value.write(u);
    return o;
  };
  c.schema = {{"type", "map"}, {"values", value.schema}};
  return c;
}

/// A JSON object whose keys are the fields of `spec`. Unknown keys are errors.
template <class S>
Codec<S> object(std::shared_ptr<const ObjectSpec<S>> spec) {
  Codec<S> c;
  c.read = [spec](S& out, const json& v, const std::string& p, const Context& ctx) {
    if (!v.is_object())
      ctx.fail(p, "got " + describe_value(v) + ", expected an object (" + spec->name + ")");
    auto find = [&](const std::string& key) -> const Field<S>* {
      for (const Field<S>& f : spec->fields)
        if (f.key == key) return &f;
      return nullptr;
    };
    for (const auto& [key, item] : v.items()) {
      if (find(key)) continue;
      std::string keys;
      for (const Field<S>& f : spec->fields) keys += (keys.empty() ? "" : ", ") + f.key;
      ctx.fail(child_pointer(p, key),
               "unknown key \"" + key + "\" in " + spec->name + ", expected one of: " + keys);
    }
    for (const Field<S>& f : spec->fields)
      if (f.schema.value("required", false) && !v.contains(f.key))
        ctx.fail(p, "missing key \"" + f.key + "\" (" + spec->name + " needs it)");
    for (const auto& group : spec->one_of) {
      std::vector<std::string> given;
      for (const std::string& key : group)
        if (v.contains(key)) given.push_back(key);
      std::string names;
      for (const std::string& key : group) names += (names.empty() ? "\"" : " | \"") + key + "\"";
      if (given.empty())
        ctx.fail(p, "got none of " + names + ", expected exactly one (" + spec->name + ")");
      if (given.size() > 1)
        ctx.fail(child_pointer(p, given[1]), "got both \"" + given[0] + "\" and \"" + given[1] +
                                                 "\", expected exactly one of " + names);
    }
    for (const Field<S>& f : spec->fields)
      if (v.contains(f.key)) f.read(out, v.at(f.key), child_pointer(p, f.key), ctx);
    if (spec->finish) spec->finish(out, v);
    for (const Field<S>& f : spec->fields)
      if (v.contains(f.key) && f.applies && !f.applies(out))
        ctx.fail(child_pointer(p, f.key), "got key \"" + f.key + "\", expected it only " +
                                              f.schema.value("when", std::string()));
  };
  c.write = [spec](const S& s) {
    if (spec->omit && spec->omit(s)) return json();
    json o = json::object();
    for (const Field<S>& f : spec->fields) {
      if (f.applies && !f.applies(s)) continue;
      json v = f.write(s);
      if (!v.is_null()) o[f.key] = std::move(v);
    }
    return o;
  };
  json fields = json::array();
  for (const Field<S>& f : spec->fields) {
    json fs = f.schema;
    for (const auto& group : spec->one_of)
      for (const std::string& key : group)
        if (key == f.key) {
          fs.erase("default");
          fs["alternatives"] = group;
        }
    fields.push_back(std::move(fs));
  }
  c.schema = {
      {"type", "object"}, {"name", spec->name}, {"description", spec->doc}, {"fields", fields}};
  if (!spec->one_of.empty()) c.schema["one_of"] = spec->one_of;
  return c;
}

}  // namespace lamina::scene_detail
