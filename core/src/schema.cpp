// toml++ comes from the system package, a compiled library that prints doubles with 17
// significant digits (0.1 -> 0.10000000000000001); see to_toml_text() for how written files
// stay readable. This is the only translation unit of embank_core that includes toml++.

#include "embank/core/schema.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <locale>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include <toml++/toml.h>

#include "embank/core/error.h"

namespace embank::schema {
namespace {

using nlohmann::json;

std::string format_number(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += items[i];
  }
  return out;
}

std::string quoted_list(const std::vector<std::string>& items) {
  std::vector<std::string> q;
  q.reserve(items.size());
  for (const auto& s : items) q.push_back(quoted(s));
  return join(q, ", ");
}

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string element_path(const std::string& parent, std::size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

/// `bound` as text; a sibling bound also shows the sibling's value when `siblings` has it.
std::string bound_text(const Bound& b, const json* siblings) {
  if (b.sibling.empty()) return format_number(b.value);
  std::string s = b.sibling;
  if (siblings != nullptr) {
    const auto it = siblings->find(b.sibling);
    if (it != siblings->end() && it->is_number()) {
      s += " (= " + format_number(it->get<double>()) + ")";
    }
  }
  return s;
}

std::string describe_range(const Range& r, const json* siblings) {
  if (r.min && r.max) {
    if (r.min->sibling.empty() && r.max->sibling.empty() && !r.min->open && !r.max->open &&
        r.min->value == r.max->value) {
      return "exactly " + format_number(r.min->value);
    }
    return std::string("in ") + (r.min->open ? "(" : "[") + bound_text(*r.min, siblings) + ", " +
           bound_text(*r.max, siblings) + (r.max->open ? ")" : "]");
  }
  if (r.min) return (r.min->open ? "> " : ">= ") + bound_text(*r.min, siblings);
  if (r.max) return (r.max->open ? "< " : "<= ") + bound_text(*r.max, siblings);
  return "";
}

/// Whether `v` satisfies `r`; a sibling bound whose sibling is absent or not a number
/// (excluded by a variant) does not constrain.
bool in_range(double v, const Range& r, const json& siblings) {
  const auto resolve = [&](const Bound& b) -> std::optional<double> {
    if (b.sibling.empty()) return b.value;
    const auto it = siblings.find(b.sibling);
    if (it == siblings.end() || !it->is_number()) return std::nullopt;
    return it->get<double>();
  };
  if (r.min) {
    if (const auto lo = resolve(*r.min); lo && (r.min->open ? !(v > *lo) : !(v >= *lo))) {
      return false;
    }
  }
  if (r.max) {
    if (const auto hi = resolve(*r.max); hi && (r.max->open ? !(v < *hi) : !(v <= *hi))) {
      return false;
    }
  }
  return true;
}

std::string node_type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return n.as_array()->is_array_of_tables() ? "array of tables" : "array";
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

/// Type and, for scalars, the value: `string "abc"`, `integer 3`, `table`.
std::string node_description(const toml::node& n) {
  std::string s = node_type_name(n);
  if (const auto* v = n.as_string()) return s + " " + quoted(v->get());
  if (const auto* v = n.as_integer()) return s + " " + std::to_string(v->get());
  if (const auto* v = n.as_floating_point()) return s + " " + format_number(v->get());
  if (const auto* v = n.as_boolean()) return s + (v->get() ? " true" : " false");
  return s;
}

int line_of_node(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

/// A float from a float or integer node; nullopt for any other type.
std::optional<double> as_number(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return std::nullopt;
}

class Validator {
 public:
  explicit Validator(std::string source) : source_(std::move(source)) {}

  Resolved run(const toml::table& root, const Section& section) {
    out_.value = read_table(root, section, "", line_of_node(root));
    check_references();
    return std::move(out_);
  }

 private:
  struct PendingReference {
    const Entry* entry;
    std::string path;
    std::string value;
    int line;
  };

  [[noreturn]] void fail(int line, const std::string& path, const std::string& what) const {
    throw InputError(source_, line, path, what);
  }

  [[noreturn]] void fail_type(const toml::node& n, const std::string& path,
                              const std::string& expected) const {
    fail(line_of_node(n), path, "expected " + expected + ", got " + node_description(n));
  }

  /// The VariantKey of `key` in `variant`, or nullptr when the key does not apply.
  static const VariantKey* variant_key(const Variant& variant, std::string_view key) {
    for (const auto& k : variant.keys) {
      if (k.key == key) return &k;
    }
    return nullptr;
  }

  static bool applies(const Section& s, const Variant* variant, const Entry& e) {
    return variant == nullptr || e.key == s.discriminator ||
           variant_key(*variant, e.key) != nullptr;
  }

  static bool required_here(const Variant* variant, const Entry& e) {
    if (e.required()) return true;
    if (variant == nullptr) return false;
    const VariantKey* k = variant_key(*variant, e.key);
    return k != nullptr && k->required;
  }

  static const Range& range_here(const Variant* variant, const Entry& e) {
    if (variant != nullptr) {
      const VariantKey* k = variant_key(*variant, e.key);
      if (k != nullptr && k->range) return *k->range;
    }
    return e.range;
  }

  static bool is_table_type(const Entry& e) {
    return e.type == Type::kTable || e.type == Type::kTableArray;
  }

  json read_table(const toml::table& t, const Section& s, const std::string& path, int line) {
    out_.lines[path] = line;
    json result = json::object();

    // Gates first: the meaning of the other keys depends on them.
    for (const Entry& e : s.entries) {
      if (!(e.gate || e.key == s.discriminator)) continue;
      read_scalar(t, s, nullptr, e, path, line, result);
      check_range(s, nullptr, e, path, line, result);
    }
    const Variant* variant = nullptr;
    if (!s.discriminator.empty()) {
      const std::string value = result.at(s.discriminator).get<std::string>();
      variant = s.variant(value);
      if (variant == nullptr) {
        throw std::logic_error("schema: no variant for " + s.discriminator + " = " + value);
      }
    }

    check_unknown_keys(t, s, variant, path);

    for (const Entry& e : s.entries) {
      if (e.gate || e.key == s.discriminator || is_table_type(e)) continue;
      if (applies(s, variant, e)) read_scalar(t, s, variant, e, path, line, result);
    }
    for (const Entry& e : s.entries) {
      if (e.gate || e.key == s.discriminator || is_table_type(e)) continue;
      if (applies(s, variant, e)) check_range(s, variant, e, path, line, result);
    }
    for (const Entry& e : s.entries) {
      if (!is_table_type(e) || !applies(s, variant, e)) continue;
      const toml::node* n = t.get(e.key);
      const std::string p = child_path(path, e.key);
      if (e.type == Type::kTable) {
        if (n == nullptr) {
          result[e.key] = read_table(toml::table{}, *e.section, p, line);
        } else if (const auto* sub = n->as_table()) {
          result[e.key] = read_table(*sub, *e.section, p, line_of_node(*n));
        } else {
          fail_type(*n, p, type_name(e));
        }
      } else {
        result[e.key] = read_table_array(n, e, p, line);
      }
    }
    return result;
  }

  json read_table_array(const toml::node* n, const Entry& e, const std::string& path,
                        int parent_line) {
    json items = json::array();
    int line = parent_line;
    if (n != nullptr) {
      const auto* arr = n->as_array();
      if (arr == nullptr) fail_type(*n, path, type_name(e));
      line = line_of_node(*n);
      out_.lines[path] = line;
      for (std::size_t i = 0; i < arr->size(); ++i) {
        const toml::node& item = *arr->get(i);
        const std::string p = element_path(path, i);
        const auto* sub = item.as_table();
        if (sub == nullptr) fail_type(item, p, "table");
        items.push_back(read_table(*sub, *e.section, p, line_of_node(item)));
      }
    }
    if (items.size() < e.min_items) {
      fail(line, path,
           "expected at least " + std::to_string(e.min_items) + " [[" + e.key + "]] " +
               (e.min_items == 1 ? "entry" : "entries") + ", found " +
               std::to_string(items.size()));
    }
    for (const Entry& key : e.section->entries) {
      if (key.unique) check_unique(items, key, path);
    }
    return items;
  }

  void check_unique(const json& items, const Entry& key, const std::string& path) const {
    std::map<std::string, std::size_t> seen;
    for (std::size_t i = 0; i < items.size(); ++i) {
      const auto it = items[i].find(key.key);
      if (it == items[i].end()) continue;
      const std::string value = it->dump();
      const auto [prev, inserted] = seen.emplace(value, i);
      if (inserted) continue;
      const std::string first = child_path(element_path(path, prev->second), key.key);
      const std::string here = child_path(element_path(path, i), key.key);
      fail(out_.line_of(here), here,
           "duplicate " + key.key + " " + value + ": already used by " + first + " (line " +
               std::to_string(out_.line_of(first)) + "); values must be unique within " + path);
    }
  }

  void check_unknown_keys(const toml::table& t, const Section& s, const Variant* variant,
                          const std::string& path) const {
    // Report the earliest offending key in the file, not the first in key order.
    const toml::node* worst = nullptr;
    std::string worst_key;
    bool worst_unknown = false;
    for (const auto& [k, node] : t) {
      const std::string key(k.str());
      const Entry* e = s.find(key);
      if (e != nullptr && applies(s, variant, *e)) continue;
      if (worst == nullptr || line_of_node(node) < line_of_node(*worst)) {
        worst = &node;
        worst_key = key;
        worst_unknown = e == nullptr;
      }
    }
    if (worst == nullptr) return;
    std::vector<std::string> allowed;
    for (const Entry& e : s.entries) {
      if (applies(s, variant, e)) allowed.push_back(e.key);
    }
    const std::string allowed_text = allowed.empty() ? "(none)" : join(allowed, ", ");
    const std::string p = child_path(path, worst_key);
    if (worst_unknown) {
      fail(line_of_node(*worst), p, "unknown key; allowed keys here: " + allowed_text);
    }
    fail(line_of_node(*worst), p,
         "does not apply when " + s.discriminator + " = " + quoted(variant->value) +
             "; allowed keys then: " + allowed_text);
  }

  void read_scalar(const toml::table& t, const Section& s, const Variant* variant, const Entry& e,
                   const std::string& path, int table_line, json& result) {
    const std::string p = child_path(path, e.key);
    const toml::node* n = t.get(e.key);
    if (n == nullptr) {
      if (required_here(variant, e)) {
        std::string what = "missing required key (" + type_name(e);
        if (!e.unit.empty() && e.unit != "-") what += ", " + e.unit;
        const std::string r = describe_range(range_here(variant, e), nullptr);
        if (!r.empty()) what += ", " + r;
        what += ")";
        if (variant != nullptr) {
          what += " for " + s.discriminator + " = " + quoted(variant->value);
        }
        fail(table_line, p, what);
      }
      result[e.key] = e.default_value;
      return;
    }
    out_.lines[p] = line_of_node(*n);
    result[e.key] = read_value(*n, e, p);
    if (!e.reference.empty()) {
      references_.push_back({&e, p, result[e.key].get<std::string>(), line_of_node(*n)});
    }
  }

  json read_value(const toml::node& n, const Entry& e, const std::string& path) const {
    switch (e.type) {
      case Type::kFloat: {
        const auto v = as_number(n);
        if (!v) fail_type(n, path, type_name(e));
        if (!std::isfinite(*v)) fail_type(n, path, "a finite float");
        return *v;
      }
      case Type::kInt: {
        const auto* v = n.as_integer();
        if (v == nullptr) fail_type(n, path, type_name(e));
        if (v->get() < INT_MIN || v->get() > INT_MAX) {
          fail(line_of_node(n), path,
               "integer " + std::to_string(v->get()) + " does not fit a 32-bit int");
        }
        return static_cast<int>(v->get());
      }
      case Type::kBool: {
        const auto* v = n.as_boolean();
        if (v == nullptr) fail_type(n, path, type_name(e));
        return v->get();
      }
      case Type::kString: {
        const auto* v = n.as_string();
        if (v == nullptr) fail_type(n, path, type_name(e));
        return v->get();
      }
      case Type::kEnum: {
        const auto* v = n.as_string();
        if (v == nullptr ||
            std::find(e.choices.begin(), e.choices.end(), v->get()) == e.choices.end()) {
          fail_type(n, path, type_name(e));
        }
        return v->get();
      }
      case Type::kFloatOrKeyword: {
        if (const auto* v = n.as_string()) {
          if (std::find(e.choices.begin(), e.choices.end(), v->get()) == e.choices.end()) {
            fail_type(n, path, type_name(e));
          }
          return v->get();
        }
        const auto v = as_number(n);
        if (!v) fail_type(n, path, type_name(e));
        if (!std::isfinite(*v)) fail_type(n, path, "a finite float");
        return *v;
      }
      case Type::kFloatArray: {
        const auto* arr = n.as_array();
        if (arr == nullptr) fail_type(n, path, type_name(e));
        if (e.length > 0 ? arr->size() != e.length : arr->empty()) {
          fail(line_of_node(n), path,
               "expected " + type_name(e) + ", got " + std::to_string(arr->size()) +
                   (arr->size() == 1 ? " element" : " elements"));
        }
        json values = json::array();
        bool all_zero = true;
        for (std::size_t i = 0; i < arr->size(); ++i) {
          const toml::node& item = *arr->get(i);
          const std::string p = element_path(path, i);
          const auto v = as_number(item);
          if (!v) fail_type(item, p, "float");
          if (!std::isfinite(*v)) fail_type(item, p, "a finite float");
          all_zero = all_zero && *v == 0.0;
          values.push_back(*v);
        }
        if (e.nonzero && all_zero) {
          fail(line_of_node(n), path, "expected a non-zero vector, got all zeros");
        }
        return values;
      }
      case Type::kTable:
      case Type::kTableArray:
        break;
    }
    throw std::logic_error("schema: read_value on a table entry " + path);
  }

  void check_range(const Section& s, const Variant* variant, const Entry& e,
                   const std::string& path, int table_line, const json& result) const {
    const Range& r = range_here(variant, e);
    const auto it = result.find(e.key);
    if (r.empty() || it == result.end()) return;
    const std::string p = child_path(path, e.key);
    const bool is_default = out_.lines.count(p) == 0;
    const int line = is_default ? table_line : out_.lines.at(p);
    const auto check = [&](double v, const std::string& where) {
      if (in_range(v, r, result)) return;
      // A single allowed value (format_version) reads better as "unsupported".
      const bool single = r.min && r.max && r.min->sibling.empty() && r.max->sibling.empty() &&
                          r.min->value == r.max->value;
      std::string what = (single ? "unsupported value " : "value ") + format_number(v) +
                         (is_default ? " (the default)" : "") +
                         (single ? ": expected " : " out of range: expected ") +
                         describe_range(r, &result);
      if (v < 0.0 && r.min && r.min->sibling.empty() && r.min->value == 0.0) {
        what += " (negative " + e.key + ")";
      }
      if (&r != &e.range) {
        what += " for " + s.discriminator + " = " + quoted(variant->value);
      }
      fail(line, where, what);
    };
    if (it->is_array()) {
      for (std::size_t i = 0; i < it->size(); ++i) {
        check((*it)[i].get<double>(), element_path(p, i));
      }
    } else if (it->is_number()) {
      check(it->get<double>(), p);
    }
  }

  void check_references() const {
    for (const auto& ref : references_) {
      if (ref.value.empty() && ref.entry->default_value == json("")) continue;
      std::vector<std::string> names;
      const auto arr = out_.value.find(ref.entry->reference);
      if (arr != out_.value.end() && arr->is_array()) {
        for (const auto& item : *arr) {
          const auto name = item.find("name");
          if (name != item.end() && name->is_string()) names.push_back(name->get<std::string>());
        }
      }
      if (std::find(names.begin(), names.end(), ref.value) != names.end()) continue;
      fail(ref.line, ref.path,
           quoted(ref.value) + " is not the name of any [[" + ref.entry->reference +
               "]] entry; defined names: " + (names.empty() ? "(none)" : quoted_list(names)));
    }
  }

  std::string source_;
  Resolved out_;
  std::vector<PendingReference> references_;
};

// ---- JSON -> TOML -----------------------------------------------------------------------

toml::table to_toml_table(const json& obj);
toml::array to_toml_array(const json& arr);

/// Calls `put` with the TOML value equivalent to `v`; values without one (null) are skipped,
/// so that a null member becomes an absent key.
template <typename Put>
void convert(const json& v, Put&& put) {
  switch (v.type()) {
    case json::value_t::object:
      put(to_toml_table(v));
      break;
    case json::value_t::array:
      put(to_toml_array(v));
      break;
    case json::value_t::string:
      put(v.get<std::string>());
      break;
    case json::value_t::boolean:
      put(v.get<bool>());
      break;
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      put(v.get<std::int64_t>());
      break;
    case json::value_t::number_float:
      put(v.get<double>());
      break;
    case json::value_t::null:
    case json::value_t::binary:
    case json::value_t::discarded:
      break;
  }
}

toml::table to_toml_table(const json& obj) {
  toml::table t;
  for (const auto& [key, v] : obj.items()) {
    convert(v, [&, &k = key](auto&& x) { t.insert(k, std::forward<decltype(x)>(x)); });
  }
  return t;
}

toml::array to_toml_array(const json& arr) {
  toml::array a;
  for (const auto& v : arr) {
    convert(v, [&](auto&& x) { a.push_back(std::forward<decltype(x)>(x)); });
  }
  return a;
}

/// Whether every float of `tree` reads back unchanged from its 6-significant-digit form,
/// which is what toml++ prints with relaxed_float_precision (stream default precision).
/// Then that form is used (0.1, 2.1e+11); otherwise toml++'s exact 17-digit form, so that
/// a written file always reads back to the same doubles.
bool short_floats_are_exact(const json& tree) {
  if (tree.is_number_float()) {
    const double v = tree.get<double>();
    if (!std::isfinite(v)) return true;
    std::ostringstream s;
    s.imbue(std::locale::classic());
    s << v;
    const std::string text = s.str();
    double back = 0.0;
    const auto res = std::from_chars(text.data(), text.data() + text.size(), back);
    return res.ec == std::errc() && back == v;
  }
  if (tree.is_structured()) {
    for (const auto& item : tree) {
      if (!short_floats_are_exact(item)) return false;
    }
  }
  return true;
}

toml::table tree_to_toml(const json& tree) {
  if (!tree.is_object()) throw std::invalid_argument("schema: the tree root must be an object");
  return to_toml_table(tree);
}

// ---- Documentation ------------------------------------------------------------------------

struct SectionRef {
  std::string heading;
  const Section* section;
};

void collect_sections(const Section& s, const std::string& path, bool is_array,
                      std::vector<SectionRef>& out) {
  out.push_back(
      {path.empty() ? "top level" : (is_array ? "[[" + path + "]]" : "[" + path + "]"), &s});
  for (const Entry& e : s.entries) {
    if (e.section != nullptr) {
      collect_sections(*e.section, child_path(path, e.key), e.type == Type::kTableArray, out);
    }
  }
}

std::string json_value_text(const json& v) {
  if (v.is_number_float()) {
    std::string s = format_number(v.get<double>());
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
  }
  if (v.is_array()) {
    std::vector<std::string> items;
    for (const auto& x : v) items.push_back(json_value_text(x));
    return "[" + join(items, ", ") + "]";
  }
  return v.dump();
}

std::string default_text(const Entry& e) {
  if (e.type == Type::kTable || e.type == Type::kTableArray) return "";
  if (e.required()) return "required";
  return json_value_text(e.default_value);
}

std::string type_column(const Entry& e) { return e.type == Type::kEnum ? "string" : type_name(e); }

/// Everything that constrains the value besides its type.
std::string allowed_text(const Entry& e) {
  std::vector<std::string> parts;
  if (e.type == Type::kEnum) parts.push_back("one of " + quoted_list(e.choices));
  if (!e.range.empty()) {
    parts.push_back((e.type == Type::kFloatArray ? "each " : "") +
                    describe_range(e.range, nullptr));
  }
  if (e.type == Type::kTableArray && e.min_items > 0) {
    parts.push_back("at least " + std::to_string(e.min_items));
  }
  if (e.nonzero) parts.push_back("non-zero");
  if (e.unique) parts.push_back("unique");
  if (!e.reference.empty()) {
    std::string r = "name of a [[" + e.reference + "]] entry";
    if (e.default_value == json("")) r += " or empty";
    parts.push_back(r);
  }
  return join(parts, "; ");
}

std::string variant_key_text(const Section& s, const VariantKey& k) {
  std::string text = k.key;
  std::vector<std::string> notes;
  const Entry* e = s.find(k.key);
  if (k.required || (e != nullptr && e->required())) notes.push_back("required");
  if (k.range) notes.push_back(describe_range(*k.range, nullptr));
  if (!notes.empty()) text += " (" + join(notes, ", ") + ")";
  return text;
}

std::string md_cell(std::string s) {
  for (std::size_t pos = 0; (pos = s.find('|', pos)) != std::string::npos; pos += 2) {
    s.replace(pos, 1, "\\|");
  }
  return s;
}

std::string md_code(const std::string& s) { return s.empty() ? "" : "`" + s + "`"; }

json range_json(const Range& r) {
  json j = json::object();
  const auto bound = [](const Bound& b) {
    json jb = {{"open", b.open}};
    if (b.sibling.empty()) {
      jb["value"] = b.value;
    } else {
      jb["key"] = b.sibling;
    }
    return jb;
  };
  if (r.min) j["min"] = bound(*r.min);
  if (r.max) j["max"] = bound(*r.max);
  return j;
}

const char* type_id(Type t) {
  switch (t) {
    case Type::kFloat:
      return "float";
    case Type::kInt:
      return "integer";
    case Type::kBool:
      return "boolean";
    case Type::kString:
      return "string";
    case Type::kEnum:
      return "enum";
    case Type::kFloatArray:
      return "float_array";
    case Type::kFloatOrKeyword:
      return "float_or_keyword";
    case Type::kTable:
      return "table";
    case Type::kTableArray:
      return "table_array";
  }
  return "";
}

json section_json(const Section& s) {
  json j = {{"doc", s.doc}, {"keys", json::array()}};
  for (const Entry& e : s.entries) {
    json je = {{"key", e.key}, {"type", type_id(e.type)}, {"doc", e.doc}, {"unit", e.unit}};
    if (e.type != Type::kTable && e.type != Type::kTableArray) {
      je["required"] = e.required();
      if (!e.required()) je["default"] = e.default_value;
    }
    if (!e.range.empty()) je["range"] = range_json(e.range);
    if (!e.choices.empty()) je["choices"] = e.choices;
    if (e.type == Type::kFloatArray) je["length"] = e.length;
    if (e.type == Type::kTableArray) je["min_items"] = e.min_items;
    if (e.unique) je["unique"] = true;
    if (e.nonzero) je["nonzero"] = true;
    if (!e.reference.empty()) je["reference"] = e.reference;
    if (e.section != nullptr) je["section"] = section_json(*e.section);
    j["keys"].push_back(je);
  }
  if (!s.discriminator.empty()) {
    j["discriminator"] = s.discriminator;
    j["variants"] = json::array();
    for (const Variant& v : s.variants) {
      json jv = {{"value", v.value}, {"doc", v.doc}, {"keys", json::array()}};
      for (const VariantKey& k : v.keys) {
        json jk = {{"key", k.key}, {"required", k.required}};
        if (k.range) jk["range"] = range_json(*k.range);
        jv["keys"].push_back(jk);
      }
      j["variants"].push_back(jv);
    }
  }
  return j;
}

Entry make_entry(std::string key, Type type, json dflt, Range range, std::string unit,
                 std::string doc) {
  Entry e;
  e.key = std::move(key);
  e.type = type;
  e.default_value = std::move(dflt);
  e.range = std::move(range);
  e.unit = std::move(unit);
  e.doc = std::move(doc);
  return e;
}

}  // namespace

// ---- Declarations ---------------------------------------------------------------------------

std::string Range::describe() const { return describe_range(*this, nullptr); }

Range gt(double v) { return {Bound{v, "", true}, std::nullopt}; }
Range ge(double v) { return {Bound{v, "", false}, std::nullopt}; }
Range lt(double v) { return {std::nullopt, Bound{v, "", true}}; }
Range le(double v) { return {std::nullopt, Bound{v, "", false}}; }
Range gt(std::string sibling) { return {Bound{0.0, std::move(sibling), true}, std::nullopt}; }
Range ge(std::string sibling) { return {Bound{0.0, std::move(sibling), false}, std::nullopt}; }
Range between(double lo, bool lo_open, double hi, bool hi_open) {
  return {Bound{lo, "", lo_open}, Bound{hi, "", hi_open}};
}
Range exactly(double v) { return between(v, false, v, false); }

Entry real(std::string key, nlohmann::json dflt, Range range, std::string unit, std::string doc) {
  if (dflt.is_number()) dflt = dflt.get<double>();
  return make_entry(std::move(key), Type::kFloat, std::move(dflt), std::move(range),
                    std::move(unit), std::move(doc));
}

Entry integer(std::string key, nlohmann::json dflt, Range range, std::string unit,
              std::string doc) {
  return make_entry(std::move(key), Type::kInt, std::move(dflt), std::move(range), std::move(unit),
                    std::move(doc));
}

Entry boolean(std::string key, nlohmann::json dflt, std::string doc) {
  return make_entry(std::move(key), Type::kBool, std::move(dflt), {}, "", std::move(doc));
}

Entry text(std::string key, nlohmann::json dflt, std::string doc) {
  return make_entry(std::move(key), Type::kString, std::move(dflt), {}, "", std::move(doc));
}

Entry choice(std::string key, nlohmann::json dflt, std::vector<std::string> choices,
             std::string doc) {
  Entry e = make_entry(std::move(key), Type::kEnum, std::move(dflt), {}, "", std::move(doc));
  e.choices = std::move(choices);
  return e;
}

Entry reals(std::string key, std::size_t length, nlohmann::json dflt, Range range, std::string unit,
            std::string doc) {
  if (dflt.is_array()) {
    for (auto& v : dflt) v = v.get<double>();
  }
  Entry e = make_entry(std::move(key), Type::kFloatArray, std::move(dflt), std::move(range),
                       std::move(unit), std::move(doc));
  e.length = length;
  return e;
}

Entry real_or_keyword(std::string key, nlohmann::json dflt, std::vector<std::string> keywords,
                      Range range, std::string unit, std::string doc) {
  if (dflt.is_number()) dflt = dflt.get<double>();
  Entry e = make_entry(std::move(key), Type::kFloatOrKeyword, std::move(dflt), std::move(range),
                       std::move(unit), std::move(doc));
  e.choices = std::move(keywords);
  return e;
}

Entry table(std::string key, const Section& section, std::string doc) {
  Entry e = make_entry(std::move(key), Type::kTable, nullptr, {}, "", std::move(doc));
  e.section = &section;
  return e;
}

Entry tables(std::string key, const Section& section, std::size_t min_items, std::string doc) {
  Entry e = make_entry(std::move(key), Type::kTableArray, nullptr, {}, "", std::move(doc));
  e.section = &section;
  e.min_items = min_items;
  return e;
}

namespace {

const Binding& binding_of(const Entry& e, std::type_index type) {
  if (!e.binding.bound())
    throw std::logic_error("schema: key " + e.key + " is not bound to a member");
  if (e.binding.object_type != type) {
    throw std::logic_error("schema: key " + e.key + " is bound to a member of " +
                           e.binding.object_type.name() + ", not of " + type.name());
  }
  return e.binding;
}

}  // namespace

void read_table(const Section& section, const nlohmann::json& table, void* object,
                std::type_index type) {
  for (const Entry& e : section.entries) {
    const Binding& b = binding_of(e, type);
    const auto it = table.find(e.key);
    if (it != table.end()) b.read(*it, object);
  }
}

nlohmann::json write_table(const Section& section, const void* object, std::type_index type) {
  json out = json::object();
  const Variant* variant = nullptr;
  if (!section.discriminator.empty()) {
    const Entry* d = section.find(section.discriminator);
    if (d == nullptr)
      throw std::logic_error("schema: discriminator " + section.discriminator + " not declared");
    const json value = binding_of(*d, type).write(object);
    variant = section.variant(value.get<std::string>());
    if (variant == nullptr)
      throw std::logic_error("schema: no variant " + value.dump() + " of " + d->key);
    out[d->key] = value;
  }
  for (const Entry& e : section.entries) {
    const Binding& b = binding_of(e, type);
    if (variant != nullptr && e.key != section.discriminator) {
      bool allowed = false;
      for (const VariantKey& k : variant->keys) allowed = allowed || k.key == e.key;
      if (!allowed) continue;
    }
    out[e.key] = b.write(object);
  }
  return out;
}

const Entry* Section::find(std::string_view key) const {
  for (const Entry& e : entries) {
    if (e.key == key) return &e;
  }
  return nullptr;
}

const Variant* Section::variant(std::string_view value) const {
  for (const Variant& v : variants) {
    if (v.value == value) return &v;
  }
  return nullptr;
}

std::string type_name(const Entry& e) {
  switch (e.type) {
    case Type::kFloat:
      return "float";
    case Type::kInt:
      return "integer";
    case Type::kBool:
      return "boolean";
    case Type::kString:
      return "string";
    case Type::kEnum:
      return "one of " + quoted_list(e.choices);
    case Type::kFloatArray:
      return e.length > 0 ? "array of " + std::to_string(e.length) + " floats" : "array of one or more floats";
    case Type::kFloatOrKeyword:
      return "float or " + quoted_list(e.choices);
    case Type::kTable:
      return "table";
    case Type::kTableArray:
      return "array of tables";
  }
  return "";
}

// ---- Validation ---------------------------------------------------------------------------

int Resolved::line_of(const std::string& path) const {
  std::string p = path;
  while (true) {
    const auto it = lines.find(p);
    if (it != lines.end()) return it->second;
    if (p.empty()) return 0;
    const auto cut = p.find_last_of(".[");
    p = cut == std::string::npos ? std::string() : p.substr(0, cut);
  }
}

Resolved validate_toml_text(const std::string& text, const std::string& source_name,
                            const Section& root) {
  toml::table doc;
  try {
    doc = toml::parse(std::string_view(text), std::string_view(source_name));
  } catch (const toml::parse_error& err) {
    throw InputError(source_name, static_cast<int>(err.source().begin.line), "",
                     "TOML syntax error: " + std::string(err.description()));
  }
  return Validator(source_name).run(doc, root);
}

Resolved validate_tree(const nlohmann::json& tree, const std::string& source_name,
                       const Section& root) {
  return Validator(source_name).run(tree_to_toml(tree), root);
}

std::string to_toml_text(const nlohmann::json& tree) {
  const toml::table table = tree_to_toml(tree);
  std::ostringstream out;
  if (short_floats_are_exact(tree)) {
    out << toml::toml_formatter(
        table, toml::toml_formatter::default_flags | toml::format_flags::relaxed_float_precision);
  } else {
    out << table;
  }
  out << "\n";
  return out.str();
}

// ---- Documentation ------------------------------------------------------------------------

std::string describe_text(const Section& root, const std::string& title) {
  std::vector<SectionRef> sections;
  collect_sections(root, "", false, sections);
  std::string out = title + "\n";
  for (const SectionRef& ref : sections) {
    const Section& s = *ref.section;
    out += "\n" + ref.heading + "\n";
    if (!s.doc.empty()) out += "  " + s.doc + "\n";
    std::vector<std::array<std::string, 6>> rows = {
        {"key", "type", "default", "allowed", "unit", "description"}};
    for (const Entry& e : s.entries) {
      rows.push_back({e.key, type_column(e), default_text(e), allowed_text(e), e.unit, e.doc});
    }
    std::array<std::size_t, 6> width{};
    for (const auto& row : rows) {
      for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
    }
    for (const auto& row : rows) {
      std::string line = " ";
      for (std::size_t c = 0; c < row.size(); ++c) {
        line += " " + row[c];
        if (c + 1 < row.size()) line += std::string(width[c] - row[c].size(), ' ');
      }
      out += line + "\n";
    }
    if (!s.discriminator.empty()) {
      out += "  keys allowed for each " + s.discriminator +
             " (any other is an error; \"required\" applies only where allowed):\n";
      for (const Variant& v : s.variants) {
        std::vector<std::string> keys;
        for (const VariantKey& k : v.keys) keys.push_back(variant_key_text(s, k));
        out += "    " + v.value + ": " + (keys.empty() ? "(none)" : join(keys, ", ")) + "\n";
        if (!v.doc.empty()) out += "      " + v.doc + "\n";
      }
    }
  }
  return out;
}

std::string describe_markdown(const Section& root, const std::string& title,
                              const std::string& intro) {
  std::vector<SectionRef> sections;
  collect_sections(root, "", false, sections);
  std::string out = "# " + title + "\n\n" + intro;
  if (!intro.empty() && intro.back() != '\n') out += "\n";
  for (const SectionRef& ref : sections) {
    const Section& s = *ref.section;
    out += "\n## " +
           (ref.heading == "top level" ? std::string("Top level") : md_code(ref.heading)) + "\n\n";
    if (!s.doc.empty()) out += s.doc + "\n\n";
    out += "| Key | Type | Default | Allowed | Unit | Description |\n";
    out += "|---|---|---|---|---|---|\n";
    for (const Entry& e : s.entries) {
      const std::string dflt = default_text(e);
      out += "| " + md_code(e.key) + " | " + md_cell(type_column(e)) + " | " +
             (dflt == "required" || dflt.empty() ? dflt : md_code(dflt)) + " | " +
             md_cell(allowed_text(e)) + " | " + md_cell(e.unit) + " | " + md_cell(e.doc) + " |\n";
    }
    if (!s.discriminator.empty()) {
      out += "\nKeys allowed for each `" + s.discriminator +
             "` (any other key is an error; a key marked required above is required only where "
             "it is allowed):\n\n";
      out += "| `" + s.discriminator + "` | Keys | Meaning |\n|---|---|---|\n";
      for (const Variant& v : s.variants) {
        std::vector<std::string> keys;
        for (const VariantKey& k : v.keys) keys.push_back(md_cell(variant_key_text(s, k)));
        out += "| " + md_code(v.value) + " | " + (keys.empty() ? "(none)" : join(keys, ", ")) +
               " | " + md_cell(v.doc) + " |\n";
      }
    }
  }
  return out;
}

nlohmann::json describe_json(const Section& root) { return section_json(root); }

}  // namespace embank::schema
