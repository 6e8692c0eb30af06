#pragma once
// Scene files: TOML, validated against a schema before anything runs.
//
// A schema lists every key a scene may hold, with its type, unit, default, valid range or
// choices and a line of documentation. Validation reports every problem at once, each with the
// file, line and key path: unknown keys (naming the closest valid key), wrong types, values out of
// range, missing required keys. Set-up code adds the checks that relate keys to each other with
// Scene::error, and they are reported the same way. Defaults are filled in, so the resolved scene
// (printed by `slurry check` and stored in every output file) states every value used.

#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace slurry {

enum class KeyKind { boolean, integer, real, string, choice, int_array, real_array, string_array };

struct KeySpec {
  std::string path;          // dotted, e.g. "grid.n"
  KeyKind kind = KeyKind::real;
  std::string unit;          // SI unit, "1" for dimensionless, "" where none applies
  std::string doc;
  bool required = false;
  std::string default_toml;  // TOML literal of the default; empty: no default (key optional)
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;  // exclusive bounds
  std::vector<std::string> choices;         // for KeyKind::choice and string_array
  int min_len = 0, max_len = std::numeric_limits<int>::max();  // for arrays
};

class Schema {
 public:
  // Builders return the new key so callers can tune it: schema.real("time.cfl", ...).range(0, 1).
  class Ref {
   public:
    explicit Ref(KeySpec& k) : k_(k) {}
    Ref& range(double lo, double hi, bool lo_open = false, bool hi_open = false);
    Ref& positive() { return range(0.0, std::numeric_limits<double>::infinity(), true); }
    Ref& non_negative() { return range(0.0, std::numeric_limits<double>::infinity()); }
    Ref& length(int lo, int hi);
    Ref& required();

   private:
    KeySpec& k_;
  };

  Ref add(KeySpec k);
  Ref boolean(const std::string& path, bool def, const std::string& doc);
  Ref integer(const std::string& path, long long def, const std::string& unit, const std::string& doc);
  Ref real(const std::string& path, double def, const std::string& unit, const std::string& doc);
  Ref string(const std::string& path, const std::string& def, const std::string& doc);
  Ref choice(const std::string& path, const std::string& def, std::vector<std::string> choices,
             const std::string& doc);
  Ref int_array(const std::string& path, const std::string& def_toml, const std::string& unit,
                const std::string& doc);
  Ref real_array(const std::string& path, const std::string& def_toml, const std::string& unit,
                 const std::string& doc);
  Ref string_array(const std::string& path, const std::string& def_toml, std::vector<std::string> choices,
                   const std::string& doc);
  void merge(const Schema& other);

  const KeySpec* find(const std::string& path) const;
  bool is_table(const std::string& path) const;  // a proper prefix of some key
  // The valid key or table closest to `path` (edit distance), for "did you mean".
  std::string closest(const std::string& path) const;
  const std::vector<KeySpec>& keys() const { return keys_; }

 private:
  std::vector<KeySpec> keys_;
};

// Every problem found in a scene, one line each ("file:line: key: reason").
class SceneError : public std::runtime_error {
 public:
  explicit SceneError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

// A scene as read: the raw TOML table, where each value came from, and any overrides.
struct SceneSource {
  std::string file;
  toml::table table;
  std::map<std::string, std::string> origin;  // key path -> "file:line:col" or "--set"
};

// Parses `file` (throws SceneError on a syntax error, with its line) and applies `overrides`
// of the form "a.b=value" (a TOML value; bare words are taken as strings).
SceneSource read_scene(const std::string& file, const std::vector<std::string>& overrides);
SceneSource parse_scene_text(const std::string& text, const std::string& name,
                             const std::vector<std::string>& overrides);

class Scene {
 public:
  Scene() = default;
  // Validates `src` against `schema`; throws SceneError listing every problem.
  Scene(const SceneSource& src, const Schema& schema);

  bool has(const std::string& path) const;
  bool get_bool(const std::string& path) const;
  long long get_int(const std::string& path) const;
  double get_real(const std::string& path) const;
  std::string get_string(const std::string& path) const;
  std::vector<long long> get_int_array(const std::string& path) const;
  std::vector<double> get_real_array(const std::string& path) const;
  std::vector<std::string> get_string_array(const std::string& path) const;

  // Where a key's value came from: "file:line:col", "--set", or "default".
  std::string where(const std::string& path) const;
  // Records a problem found by set-up code; throw_if_errors() reports them all.
  void error(const std::string& path, const std::string& message);
  void throw_if_errors() const;
  bool has_errors() const { return !errors_.empty(); }

  const std::string& file() const { return file_; }
  const toml::table& table() const { return table_; }
  std::string to_toml() const;

 private:
  const toml::node& node(const std::string& path) const;
  std::string file_;
  toml::table table_;
  std::map<std::string, std::string> origin_;
  std::vector<std::string> errors_;
};

// Parses a resolved scene stored as TOML text (e.g. in an output file); no validation.
Scene scene_from_resolved_text(const std::string& text, const std::string& name, const Schema& schema);

// Markdown reference of every key in a schema, for docs/.
std::string schema_markdown(const Schema& schema);

std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace slurry
