// A component's config keys, declared once beside the options struct they fill, in a
// <component>_keys.cc of its folder (the lines below are an illustration):
//
//   const ConfigTable<TrainerOptions>& TrainerKeys() {
//     using O = TrainerOptions;
//     static const ConfigTable<O> table = ConfigTable<O>("the solver's training step (trainer_keys.cc)")
//         .Field("learner.grad_clip", &O::grad_clip, InRange("[0,inf)"), "global gradient-norm clip (0: off)")
//         .Field("learner.discount", Member(&O::loss, &ImpalaLossOptions::discount), InRange("[0,1]"), "gamma")
//         .Enum("learner.mode", &O::mode, {{"fast", Mode::kFast}, {"exact", Mode::kExact}}, "one line")
//         .Field("learner.source", &O::source, Choices(&RegisteredSources), "names known at run time")
//         .Key("learner.publish_every", 1, InRange("[1,inf]"), "a key that fills no struct, read by name");
//     return table;
//   }
//   namespace { const ConfigRegistrar kTrainerKeys(TrainerKeys()); }   // joins the schema
//   ... TrainerOptions::FromConfig(cfg) is TrainerKeys().Read(cfg).
//
// A bound key's default is the member's value in a default-constructed T, so the member
// initializer is the one statement of the default; its range or choices are checked once, when
// a value is set (CheckConstraint); Read() fills the struct, Check() holds a struct built in code
// to the same ranges (so a Validate() need not restate them). Types: int, int64_t, float,
// double, bool, std::string, std::vector<int | int64_t | float | double>, std::optional of a
// scalar (always set from the config), and enums through a name -> value list whose names are
// the allowed values.
//
// The table's translation unit must be linked into every executable (one YAML file drives every
// process, so each must know every key): list it in the folder's ssc_config_table(...) in
// CMake, never in a static library, where an unreferenced registrar would be dropped.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/base/check.h"
#include "common/base/config.h"
#include "common/base/status.h"

namespace ssc {

// What a key allows beyond its type.
struct Constraint {
  std::string text;         // "[lo,hi]" (numbers, list elements) or "a|b|c" (strings)
  ConfigChoicesFn choices;  // string keys: the allowed values, asked when a value is checked
};
// "[lo,hi]", '(' / ')' for open ends, "inf" / "-inf" for no bound.
inline Constraint InRange(std::string range) { return {std::move(range), {}}; }
inline Constraint Choices(std::vector<std::string> names) {
  std::string text;
  for (const std::string& n : names) {
    if (!text.empty()) text += '|';
    text += n;
  }
  return {std::move(text), {}};
}
// Allowed names computed when a value is checked, e.g. Choices(&RegisteredGoalSources).
inline Constraint Choices(ConfigChoicesFn names) { return {{}, std::move(names)}; }

// A nested member: Member(&Options::loss, &LossOptions::discount) reaches options.loss.discount.
template <class... Ms>
auto Member(Ms... members) {
  return [=](auto& object) -> auto& { return (object .* ... .* members); };
}

namespace config_internal {

// Shortest text that reads back as the same value; fixed notation where that is how people
// write it (0.0002, not 2e-04). The bounds are compared in F: the float nearest 1e-6 lies
// below the double 1e-6, and a float default of 1e-6 reads 0.000001 like the double one.
template <class F>
std::string FormatFloat(F v) {
  char buf[64];
  const F a = std::fabs(v);
  const bool fixed = a == 0 || (a >= static_cast<F>(1e-6) && a < static_cast<F>(1e15));
  auto r = fixed ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                 : std::to_chars(buf, buf + sizeof buf, v);
  SSC_CHECK(r.ec == std::errc());
  return std::string(buf, r.ptr);
}

// A member type's config type, its text (defaults, Check) and its value read from a config.
template <class V>
struct Codec {
  static_assert(sizeof(V) == 0, "ConfigTable: unsupported member type");
};
template <class V>
  requires std::is_integral_v<V> && (!std::is_same_v<V, bool>)
struct Codec<V> {
  static constexpr ConfigType kType = ConfigType::kInt;
  static std::string Format(V v) { return std::to_string(v); }
  static Result<V> Cast(int64_t v, const std::string& key) {
    bool fits = v >= 0 ? static_cast<uint64_t>(v) <= static_cast<uint64_t>(std::numeric_limits<V>::max())
                       : std::is_signed_v<V> && v >= static_cast<int64_t>(std::numeric_limits<V>::min());
    if (!fits) return InvalidArgument("config key '" + key + "': " + std::to_string(v) + " does not fit its field");
    return static_cast<V>(v);
  }
  static Result<V> Read(const Config& cfg, const std::string& key) { return Cast(cfg.Int(key), key); }
};
template <class V>
  requires std::is_floating_point_v<V>
struct Codec<V> {
  static constexpr ConfigType kType = ConfigType::kFloat;
  static std::string Format(V v) { return FormatFloat(v); }
  static Result<V> Read(const Config& cfg, const std::string& key) { return static_cast<V>(cfg.Float(key)); }
};
template <>
struct Codec<bool> {
  static constexpr ConfigType kType = ConfigType::kBool;
  static std::string Format(bool v) { return v ? "true" : "false"; }
  static Result<bool> Read(const Config& cfg, const std::string& key) { return cfg.Bool(key); }
};
template <>
struct Codec<std::string> {
  static constexpr ConfigType kType = ConfigType::kString;
  static std::string Format(const std::string& v) { return v; }
  static Result<std::string> Read(const Config& cfg, const std::string& key) { return cfg.Str(key); }
};
template <class E>
  requires(!std::is_same_v<E, bool>)
struct Codec<std::vector<E>> {
  static constexpr ConfigType kType = std::is_integral_v<E> ? ConfigType::kIntList : ConfigType::kFloatList;
  static std::string Format(const std::vector<E>& v) {
    std::string out;
    for (const E& e : v) {
      if (!out.empty()) out += ',';
      out += Codec<E>::Format(e);
    }
    return out;
  }
  static Result<std::vector<E>> Read(const Config& cfg, const std::string& key) {
    std::vector<E> out;
    if constexpr (std::is_integral_v<E>) {
      for (int64_t v : cfg.IntList(key)) {
        SSC_ASSIGN_OR_RETURN(E e, Codec<E>::Cast(v, key));
        out.push_back(e);
      }
    } else {
      for (double v : cfg.FloatList(key)) out.push_back(static_cast<E>(v));
    }
    return out;
  }
};
template <class V>
struct Codec<std::optional<V>> {
  static constexpr ConfigType kType = Codec<V>::kType;
  static std::string Format(const std::optional<V>& v) {
    SSC_CHECK_MSG(v.has_value(), "a config-bound optional member needs a default value");
    return Codec<V>::Format(*v);
  }
  static Result<std::optional<V>> Read(const Config& cfg, const std::string& key) {
    SSC_ASSIGN_OR_RETURN(V v, Codec<V>::Read(cfg, key));
    return std::optional<V>(std::move(v));
  }
};

// The config type of a plain key's C++ default value.
template <class V>
using PlainType = std::conditional_t<std::is_convertible_v<V, std::string> && !std::is_same_v<V, bool>, std::string,
                                     std::remove_cvref_t<V>>;

}  // namespace config_internal

template <class T>
class ConfigTable {
 public:
  // `owner` names the component in errors (a key declared twice names both owners).
  explicit ConfigTable(std::string owner) : owner_(std::move(owner)) {}

  // A key that fills `member` (&T::m, or Member(&T::a, &A::m) for a nested one).
  template <class Ref>
  ConfigTable& Field(std::string key, Ref member, Constraint constraint, std::string doc) {
    using V = std::remove_cvref_t<std::invoke_result_t<Ref, T&>>;
    using C = config_internal::Codec<V>;
    const T defaults{};
    Add(ConfigKey{key, C::kType, C::Format(std::invoke(member, defaults)), std::move(doc), std::move(constraint.text),
                  std::move(constraint.choices)},
        [key, member](const Config& cfg, T& out) -> Status {
          SSC_ASSIGN_OR_RETURN(V v, C::Read(cfg, key));
          std::invoke(member, out) = std::move(v);
          return Status::Ok();
        },
        [member](const T& value) { return C::Format(std::invoke(member, value)); });
    return *this;
  }
  template <class Ref>
  ConfigTable& Field(std::string key, Ref member, std::string doc) {
    return Field(std::move(key), std::move(member), Constraint{}, std::move(doc));
  }

  // An enum member: the names are the allowed values (in this order in errors).
  template <class Ref, class E = std::remove_cvref_t<std::invoke_result_t<Ref, T&>>>
  ConfigTable& Enum(std::string key, Ref member, std::vector<std::pair<std::string, std::type_identity_t<E>>> names,
                    std::string doc) {
    static_assert(std::is_enum_v<E>, "Enum() binds an enum member");
    std::vector<std::string> allowed;
    for (const auto& [name, value] : names) allowed.push_back(name);
    auto format = [member, names](const T& value) {
      for (const auto& [name, v] : names) {
        if (v == std::invoke(member, value)) return name;
      }
      SSC_CHECK_MSG(false, "an enum value without a config name");
      return std::string();
    };
    const T defaults{};
    const std::string allowed_text = Choices(allowed).text;
    Add(ConfigKey{key, ConfigType::kString, format(defaults), std::move(doc), allowed_text},
        [key, member, names, allowed_text](const Config& cfg, T& out) -> Status {
          const std::string& s = cfg.Str(key);
          for (const auto& [name, v] : names) {
            if (name == s) {
              std::invoke(member, out) = v;
              return Status::Ok();
            }
          }
          return InvalidArgument("config key '" + key + "': '" + s + "' is not one of " + allowed_text);
        },
        format);
    return *this;
  }

  // A key that fills no struct (read by name with Config::Int / Str / ...): its default is
  // given here, its type is that of the default (an integer, a number, a bool, a string, a
  // vector of integers or numbers).
  template <class V>
  ConfigTable& Key(std::string key, const V& default_value, Constraint constraint, std::string doc) {
    using P = config_internal::PlainType<V>;
    using C = config_internal::Codec<P>;
    Add(ConfigKey{std::move(key), C::kType, C::Format(P(default_value)), std::move(doc), std::move(constraint.text),
                  std::move(constraint.choices)},
        {}, {});
    return *this;
  }
  template <class V>
  ConfigTable& Key(std::string key, const V& default_value, std::string doc) {
    return Key(std::move(key), default_value, Constraint{}, std::move(doc));
  }
  // A map whose sub-keys (key.NAME) are accepted as they are and validated by their reader.
  ConfigTable& OpenMap(std::string key, std::string doc) {
    Add(ConfigKey{std::move(key), ConfigType::kOpenMap, "", std::move(doc)}, {}, {});
    return *this;
  }

  // A default-constructed T with every bound key's value from `cfg`.
  Result<T> Read(const Config& cfg) const {
    T out{};
    SSC_RETURN_IF_ERROR(ReadInto(cfg, out));
    return out;
  }
  // Sets every bound member of `out` from `cfg`, leaving the others as they are.
  Status ReadInto(const Config& cfg, T& out) const {
    for (const Entry& e : entries_) {
      if (e.read) SSC_RETURN_IF_ERROR(e.read(cfg, out));
    }
    return Status::Ok();
  }
  // Every bound member of a struct built in code against its key's range or choices (the same
  // check as when the config sets it); the error names the key.
  Status Check(const T& value) const {
    for (const Entry& e : entries_) {
      if (e.format) SSC_RETURN_IF_ERROR(CheckConstraint(e.spec, e.format(value)));
    }
    return Status::Ok();
  }

  const std::string& owner() const { return owner_; }
  std::vector<ConfigKey> keys() const {
    std::vector<ConfigKey> out;
    for (const Entry& e : entries_) out.push_back(e.spec);
    return out;
  }

 private:
  struct Entry {
    ConfigKey spec;
    std::function<Status(const Config&, T&)> read;     // empty for plain keys
    std::function<std::string(const T&)> format;       // empty for plain keys
  };
  void Add(ConfigKey spec, std::function<Status(const Config&, T&)> read, std::function<std::string(const T&)> format) {
    SSC_CHECK_MSG(spec.doc.find('\n') == std::string::npos, "config key doc is one line: " + spec.key);
    entries_.push_back(Entry{std::move(spec), std::move(read), std::move(format)});
  }

  std::string owner_;
  std::vector<Entry> entries_;
};

// Keys that fill no struct only.
struct NoStruct {};
using PlainConfigTable = ConfigTable<NoStruct>;

// Adds a table's keys to the global registry at static initialisation:
//   namespace { const ConfigRegistrar kKeys(MyKeys()); }
class ConfigRegistrar {
 public:
  template <class T>
  explicit ConfigRegistrar(const ConfigTable<T>& table) {
    ConfigRegistry::Global().Add(table.owner(), table.keys());
  }
  ConfigRegistrar(std::string_view owner, const std::vector<ConfigKey>& keys) {
    ConfigRegistry::Global().Add(owner, keys);
  }
};

}  // namespace ssc
