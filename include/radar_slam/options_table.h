// One key table per options struct: every option's name, kind, bounds, unit
// and meaning, written once, and used by everything that reads or shows it:
// rosparam (through a reader the ROS glue passes in), the offline tools'
// `--set section.key=value`, dynamic_reconfigure (bounds checked against the
// .cfg by a test), `--help` and the README table (ParamDoc). The defaults are
// the struct's own member initialisers: docs() reads them from a
// default-constructed struct, so there is one source per default and per limit.
// ROS-free.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "radar_slam/param_doc.h"

namespace radar_slam {

// The one-line error of a refused option value; what() names the option.
class OptionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

enum class OptionKind { Real, Integer, Flag, Choice, Text };

// What a key is, independent of the struct it reads (shared by include()).
struct OptionKeyInfo {
  std::string name;
  OptionKind kind = OptionKind::Real;
  double min = 0.0, max = 0.0;  // Real and Integer, inclusive
  bool min_open = false;        // Real: min itself excluded
  std::vector<std::string> choices;
  std::string unit, meaning;
  bool reconfigurable = false;  // also a dynamic_reconfigure field of the same name and bounds
  std::string param;            // rosparam name, when it differs (mrpt_graphslam_2d's deciders_optimizers/NRD)
  std::string doc_default;      // the default as --help shows it, when the struct's is filled in at run time
  double scale = 1.0;           // Real: stored = given * scale (degrees given, radians stored)
  std::string word;             // Integer, Real: a word that may be given for `word_value` ("auto" for -1)
  int word_value = 0;           // a Real's word value may lie outside its bounds ("route" for a speed of 0)
};

template <class T>
class OptionTable {
 public:
  using Kind = OptionKind;
  struct Key : OptionKeyInfo {
    std::function<double&(T&)> real;
    std::function<int&(T&)> integer;
    std::function<bool&(T&)> flag;
    std::function<std::string&(T&)> text;
    // Choice and Text: the value as its name, and set by name (a Choice may
    // be a std::string or an enum; see choice()).
    std::function<std::string(T&)> get;
    std::function<void(T&, const std::string&)> put;
  };

  OptionTable& real(const std::string& name, std::function<double&(T&)> f, double min, double max,
                    const std::string& unit, const std::string& meaning, bool reconfigurable = false,
                    bool min_open = false) {
    Key k = base(name, Kind::Real, unit, meaning, reconfigurable);
    k.min = min;
    k.max = max;
    k.min_open = min_open;
    k.real = std::move(f);
    keys_.push_back(std::move(k));
    return *this;
  }
  OptionTable& integer(const std::string& name, std::function<int&(T&)> f, int min, int max, const std::string& unit,
                       const std::string& meaning, bool reconfigurable = false) {
    Key k = base(name, Kind::Integer, unit, meaning, reconfigurable);
    k.min = min;
    k.max = max;
    k.integer = std::move(f);
    keys_.push_back(std::move(k));
    return *this;
  }
  OptionTable& flag(const std::string& name, std::function<bool&(T&)> f, const std::string& meaning) {
    Key k = base(name, Kind::Flag, "", meaning, false);
    k.flag = std::move(f);
    keys_.push_back(std::move(k));
    return *this;
  }
  OptionTable& choice(const std::string& name, std::function<std::string&(T&)> f, std::vector<std::string> choices,
                      const std::string& meaning) {
    Key k = base(name, Kind::Choice, "", meaning, false);
    k.choices = std::move(choices);
    k.text = std::move(f);
    textAccess(k);
    keys_.push_back(std::move(k));
    return *this;
  }
  // A choice stored as an enum: each name with its value (the first name of a
  // value is the one shown).
  template <class E>
  OptionTable& choice(const std::string& name, std::function<E&(T&)> f,
                      std::vector<std::pair<std::string, E>> names, const std::string& meaning) {
    Key k = base(name, Kind::Choice, "", meaning, false);
    for (const auto& n : names) k.choices.push_back(n.first);
    k.get = [f, names](T& o) -> std::string {
      for (const auto& n : names)
        if (n.second == f(o)) return n.first;
      return "(" + std::to_string(static_cast<long long>(f(o))) + ")";  // not a named value
    };
    k.put = [f, names](T& o, const std::string& v) {
      for (const auto& n : names)
        if (n.first == v) f(o) = n.second;
    };
    keys_.push_back(std::move(k));
    return *this;
  }
  OptionTable& text(const std::string& name, std::function<std::string&(T&)> f, const std::string& meaning) {
    Key k = base(name, Kind::Text, "", meaning, false);
    k.text = std::move(f);
    textAccess(k);
    keys_.push_back(std::move(k));
    return *this;
  }

  // Modifiers of the key added last.
  OptionTable& param(const std::string& rosparam_name) {
    keys_.back().param = rosparam_name;
    return *this;
  }
  OptionTable& shownAs(const std::string& doc_default) {
    keys_.back().doc_default = doc_default;
    return *this;
  }
  // A key that may also be given, and is shown, as a word: an integer's
  // (vehicle_sensor_id: "auto" for -1) within the bounds, a real's also outside
  // them (the simulator's speed: "route" for 0, the route's own speed; a
  // number given is held to the bounds).
  OptionTable& word(const std::string& w, int value) {
    keys_.back().word = w;
    keys_.back().word_value = value;
    return *this;
  }
  // The default --help shows for the key `name` (one included from another table).
  OptionTable& shownAs(const std::string& name, const std::string& doc_default) {
    for (auto& k : keys_)
      if (k.name == name) k.doc_default = doc_default;
    return *this;
  }
  // The value is given and shown in degrees and stored in radians (bounds in degrees).
  OptionTable& degrees() {
    keys_.back().scale = 3.14159265358979323846 / 180.0;
    return *this;
  }

  // Every key of a member's own table, under the same names (a node's options
  // that hold a component's options struct).
  template <class U, class Member>
  OptionTable& include(const OptionTable<U>& sub, Member member_of) {
    const std::function<U&(T&)> member = member_of;
    for (const auto& s : sub.keys()) keys_.push_back(wrap(s, member));
    return *this;
  }
  // One key of a member's table, with its bounds, unit and meaning, under its
  // own name or `as` (the Doppler filter's inlier_threshold is its ego-motion
  // estimator's; ddaf's ~doppler_max_residual the filter's max_residual).
  template <class U, class Member>
  OptionTable& includeKey(const OptionTable<U>& sub, const std::string& name, Member member_of,
                          const std::string& as = "") {
    const auto* s = sub.find(name);
    if (!s) throw std::logic_error("includeKey: no key '" + name + "' (" + sub.names() + ")");
    keys_.push_back(wrap(*s, std::function<U&(T&)>(member_of)));
    if (!as.empty()) keys_.back().name = as;
    return *this;
  }

  const std::vector<Key>& keys() const { return keys_; }
  const Key* find(const std::string& name) const {
    for (const auto& k : keys_)
      if (k.name == name) return &k;
    return nullptr;
  }
  std::string names() const {
    std::string s;
    for (const auto& k : keys_) s += (s.empty() ? "" : ", ") + k.name;
    return s;
  }

  // Parses `value` strictly (the whole text, no overflow, finite) and checks
  // its bounds; throws OptionError("<prefix><key>: ...", or "parameter '<key>': ..."
  // without a prefix).
  void set(T& o, const std::string& key, const std::string& value, const std::string& prefix = "") const {
    const Key* k = find(key);
    if (!k) throw OptionError(prefix + key + ": unknown key (" + names() + ")");
    const std::string who = label(*k, prefix);
    switch (k->kind) {
      case Kind::Real: {
        if (!k->word.empty() && value == k->word) {
          k->real(o) = k->word_value;
          break;
        }
        errno = 0;
        char* e = nullptr;
        const double v = std::strtod(value.c_str(), &e);
        if (value.empty() || e == value.c_str() || *e || errno == ERANGE)
          throw OptionError(who + ": '" + value + "' is not a number" + (k->word.empty() ? "" : " or " + k->word));
        check(*k, v, prefix);
        k->real(o) = v * k->scale;
        break;
      }
      case Kind::Integer: {
        if (!k->word.empty() && value == k->word) {
          k->integer(o) = k->word_value;
          break;
        }
        errno = 0;
        char* e = nullptr;
        const long long v = std::strtoll(value.c_str(), &e, 10);
        if (value.empty() || e == value.c_str() || *e || errno == ERANGE)
          throw OptionError(who + ": '" + value + "' is not an integer" + (k->word.empty() ? "" : " or " + k->word));
        check(*k, static_cast<double>(v), prefix);
        k->integer(o) = static_cast<int>(v);
        break;
      }
      case Kind::Flag:
        if (value == "true" || value == "1") k->flag(o) = true;
        else if (value == "false" || value == "0") k->flag(o) = false;
        else throw OptionError(who + ": '" + value + "' is not true or false");
        break;
      case Kind::Choice:
        checkChoice(*k, value, prefix);
        k->put(o, value);
        break;
      case Kind::Text:
        k->put(o, value);
        break;
    }
  }

  // Every option of `o` within its bounds; throws OptionError naming the first that is not.
  void checkBounds(const T& o, const std::string& prefix = "") const {
    T m = o;  // the accessors take a T&
    for (const auto& k : keys_) {
      if (k.kind == Kind::Real) {
        if (k.word.empty() || k.real(m) != k.word_value) check(k, k.real(m) / k.scale, prefix);
      }
      else if (k.kind == Kind::Integer) check(k, k.integer(m), prefix);
      else if (k.kind == Kind::Choice) checkChoice(k, k.get(m), prefix);
    }
  }

  // Reads every option through `reader`, which is called as
  // reader(name, double&), (name, int&), (name, bool&), (name, std::string&)
  // and leaves the value as it is when the option is not given (rosparam's
  // param(name, v, v)). Bounds are checked afterwards by the caller's
  // validate(), but for a choice, which must be one of its names to be stored
  // (OptionError naming the parameter).
  template <class Reader>
  void read(T& o, Reader&& reader) const {
    for (const auto& k : keys_) {
      const std::string& name = paramName(k);
      switch (k.kind) {
        case Kind::Real: {
          const double given = k.real(o) / k.scale;
          double v = given;
          reader(name, v);
          if (v != given) k.real(o) = v * k.scale;  // untouched when not given (no round trip through the scale)
          break;
        }
        case Kind::Integer: reader(name, k.integer(o)); break;
        case Kind::Flag: reader(name, k.flag(o)); break;
        case Kind::Choice: {
          std::string v = k.get(o);
          reader(name, v);
          checkChoice(k, v, "");
          k.put(o, v);
          break;
        }
        case Kind::Text: reader(name, k.text(o)); break;
      }
    }
  }

  // The rosparam name of a key (its own name unless the table gives another).
  static const std::string& paramName(const Key& k) { return k.param.empty() ? k.name : k.param; }

  // --help and README rows, with the defaults of a default-constructed T;
  // rosparam names when `ros` (a node's --help), the keys' own otherwise (--set).
  std::vector<ParamDoc> docs(bool ros = true) const {
    T d;
    std::vector<ParamDoc> out;
    for (const auto& k : keys_) {
      ParamDoc p;
      p.name = ros ? paramName(k) : k.name;
      p.unit = k.unit;
      p.meaning = k.meaning;
      switch (k.kind) {
        case Kind::Real:
          p.value = !k.word.empty() && k.real(d) == k.word_value ? k.word : docValue(k.real(d) / k.scale);
          break;
        case Kind::Integer:
          p.value = !k.word.empty() && k.integer(d) == k.word_value ? k.word : docValue(k.integer(d));
          break;
        case Kind::Flag: p.value = docValue(k.flag(d)); break;
        case Kind::Choice:
        case Kind::Text: p.value = docValue(k.get(d)); break;
      }
      if (!k.doc_default.empty()) p.value = k.doc_default;
      out.push_back(std::move(p));
    }
    return out;
  }

 private:
  static Key base(const std::string& name, Kind kind, const std::string& unit, const std::string& meaning,
                  bool reconfigurable) {
    Key k;
    k.name = name;
    k.kind = kind;
    k.unit = unit;
    k.meaning = meaning;
    k.reconfigurable = reconfigurable;
    return k;
  }
  static void textAccess(Key& k) {
    k.get = [f = k.text](T& o) { return f(o); };
    k.put = [f = k.text](T& o, const std::string& v) { f(o) = v; };
  }
  // "--set ddaf.lnib" with a prefix, "parameter 'lnib'" (its rosparam name) without.
  static std::string label(const Key& k, const std::string& prefix) {
    return prefix.empty() ? "parameter '" + paramName(k) + "'" : prefix + k.name;
  }
  // Whole numbers in full ("2147483647", not "2.14748e+09"), others as %g.
  static std::string num(double v) {
    std::ostringstream s;
    if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15)
      s << static_cast<long long>(v);
    else
      s << v;
    return s.str();
  }
  static void check(const Key& k, double v, const std::string& prefix) {
    const bool low_ok = k.min_open ? v > k.min : v >= k.min;
    if (!(std::isfinite(v) && low_ok && v <= k.max)) {
      const std::string unit = k.unit.empty() ? "" : " " + k.unit;
      throw OptionError(label(k, prefix) + ": " + num(v) + " is outside " + (k.min_open ? "(" : "[") + num(k.min) +
                        ", " + num(k.max) + "]" + unit);
    }
  }
  static void checkChoice(const Key& k, const std::string& v, const std::string& prefix) {
    std::string list;
    for (const auto& c : k.choices) {
      if (c == v) return;
      list += (list.empty() ? "" : ", ") + c;
    }
    throw OptionError(label(k, prefix) + ": '" + v + "' is not one of " + list);
  }

  template <class SubKey, class U>
  static Key wrap(const SubKey& s, const std::function<U&(T&)>& member) {
    Key k;
    static_cast<OptionKeyInfo&>(k) = s;  // every field but the accessors
    if (s.real) k.real = [member, f = s.real](T& o) -> double& { return f(member(o)); };
    if (s.integer) k.integer = [member, f = s.integer](T& o) -> int& { return f(member(o)); };
    if (s.flag) k.flag = [member, f = s.flag](T& o) -> bool& { return f(member(o)); };
    if (s.text) k.text = [member, f = s.text](T& o) -> std::string& { return f(member(o)); };
    if (s.get) k.get = [member, f = s.get](T& o) { return f(member(o)); };
    if (s.put) k.put = [member, f = s.put](T& o, const std::string& v) { f(member(o), v); };
    return k;
  }

  std::vector<Key> keys_;
};

}  // namespace radar_slam
