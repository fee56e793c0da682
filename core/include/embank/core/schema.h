#pragma once
// Data-driven schema for TOML input files. A Section lists Entries, one declaration per key
// (type, default or required, range, unit, one-line doc, and declarative cross checks:
// unique, reference, non-zero, sibling bounds such as x_max > x_min); adding a key is adding
// one Entry. validate_toml_text() checks a document against the root Section and returns
// the resolved tree (every default filled in) as JSON with the same shape as the TOML. Trees
// built in code go through the same validator (validate_tree), so ranges and references are
// declared once and checked on both paths. The describe_* functions turn a schema into
// documentation. toml++ stays in schema.cpp.
//
// Each entry is also bound to the member of the typed struct its table fills (Entry::to):
// read_table() fills a struct from a resolved table and write_table() gives the table of a
// struct, keeping only the keys of its variant. So a key is spelled once, in its Entry.
//
// Order of the checks in each table, which decides the error reported first: gate entries
// and the discriminator; unknown keys and keys the variant excludes (the earliest in the
// file); types and missing required keys, in declaration order; ranges (sibling bounds see
// the whole table, defaults included); then sub-tables and table arrays in declaration
// order, with min_items and uniqueness per array. References are checked last, on the
// whole tree.

#include <array>
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <typeindex>
#include <typeinfo>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace embank::schema {

enum class Type {
  kFloat,  ///< TOML float or integer; stored as a JSON float; must be finite
  kInt,    ///< TOML integer that fits a C++ int
  kBool,
  kString,
  kEnum,            ///< string, one of Entry::choices
  kFloatArray,      ///< array of exactly Entry::length floats (integers accepted); length 0: one or more
  kFloatOrKeyword,  ///< a float, or one of the strings in Entry::choices (e.g. "auto")
  kTable,           ///< sub-table described by Entry::section; absent means all defaults
  kTableArray,      ///< array of tables ([[key]]) each described by Entry::section
};

/// One side of a Range: a constant, or the value of a sibling key of the same table
/// (e.g. x_max > x_min), which is compared after the whole table has been read.
struct Bound {
  double value = 0.0;
  std::string sibling;  ///< non-empty: the bound is this key's resolved value
  bool open = false;    ///< strict inequality
};

/// Allowed values of a number (each element for a float array). Empty: any finite value.
struct Range {
  std::optional<Bound> min{};
  std::optional<Bound> max{};

  bool empty() const { return !min && !max; }
  /// "> 0", ">= 1", "in (-1, 0.5)", "in (0, 1]", "> x_min", "exactly 1"; "" when empty.
  std::string describe() const;
};

Range gt(double v);
Range ge(double v);
Range lt(double v);
Range le(double v);
Range gt(std::string sibling);
Range ge(std::string sibling);
/// A two-sided range; `lo_open` / `hi_open` say whether each end is excluded.
Range between(double lo, bool lo_open, double hi, bool hi_open);
Range exactly(double v);

struct Section;

/// How a declared key reaches the member of the typed struct its table fills, and back.
/// `object` is that struct (of `object_type`); `read` sets the member from the key's
/// resolved value, `write` gives the value of the member.
struct Binding {
  std::type_index object_type = typeid(void);
  std::function<void(const nlohmann::json& value, void* object)> read;
  std::function<nlohmann::json(const void* object)> write;

  bool bound() const { return static_cast<bool>(read); }
};

/// A binding to `member` through conversions: `from(json) -> M`, `to(const M&) -> json`.
template <class S, class M, class From, class To>
Binding bind_member(M S::*member, From from, To to) {
  return Binding{
      typeid(S),
      [member, from](const nlohmann::json& v, void* o) { static_cast<S*>(o)->*member = from(v); },
      [member, to](const void* o) -> nlohmann::json {
        return to(static_cast<const S*>(o)->*member);
      }};
}

/// A binding of a struct S by two functions, for keys that are not one member (a member of
/// a member, two keys filling one array): `read(json, S&)`, `write(const S&) -> json`.
template <class S, class Read, class Write>
Binding bind_object(Read read, Write write) {
  return Binding{
      typeid(S), [read](const nlohmann::json& v, void* o) { read(v, *static_cast<S*>(o)); },
      [write](const void* o) -> nlohmann::json { return write(*static_cast<const S*>(o)); }};
}

/// A declared key. Build with the factory functions below; the set_* modifiers add the
/// cross checks that are part of the declaration.
struct Entry {
  std::string key;
  Type type = Type::kFloat;
  nlohmann::json default_value;  ///< null: required (ignored for tables and table arrays)
  Range range;
  std::string unit;  ///< SI unit, "-" for dimensionless numbers, "" for non-numbers
  std::string doc;
  std::vector<std::string> choices;  ///< kEnum values / kFloatOrKeyword keywords
  std::size_t length = 0;            ///< kFloatArray length; 0: any length >= 1
  const Section* section = nullptr;  ///< kTable / kTableArray layout
  std::size_t min_items = 0;         ///< kTableArray: fewest elements allowed
  bool unique = false;               ///< in a table array: the value differs between its elements
  bool nonzero = false;              ///< kFloatArray: not all elements zero
  bool gate = false;                 ///< checked before the rest of its table (format_version)
  std::string reference;  ///< kString: equals the `name` of an element of this root-level
                          ///< table array; "" is accepted when the default is ""
  Binding binding;        ///< the struct member the key fills (to())

  bool required() const {
    return default_value.is_null() && type != Type::kTable && type != Type::kTableArray;
  }

  Entry& set_unique() {
    unique = true;
    return *this;
  }
  Entry& set_nonzero() {
    nonzero = true;
    return *this;
  }
  Entry& set_gate() {
    gate = true;
    return *this;
  }
  Entry& set_reference(std::string table_array) {
    reference = std::move(table_array);
    return *this;
  }

  /// Binds the key to `member` of the struct S of its table: a value converted by
  /// nlohmann::json (get<M>, json(M)); a table (M a struct filled by its section); a table
  /// array (M a std::vector of such structs).
  template <class S, class M>
  Entry& to(M S::*member);
  /// Binds the key by an explicit binding (bind_member, bind_object).
  Entry& to(Binding b) {
    binding = std::move(b);
    return *this;
  }
  /// A table whose keys are members of the enclosing struct S itself (no struct of its own).
  template <class S>
  Entry& to_enclosing();
};

/// Pass as a default to declare a required key (it converts to a JSON null).
inline constexpr std::nullptr_t kRequired = nullptr;

Entry real(std::string key, nlohmann::json dflt, Range range, std::string unit, std::string doc);
Entry integer(std::string key, nlohmann::json dflt, Range range, std::string unit, std::string doc);
Entry boolean(std::string key, nlohmann::json dflt, std::string doc);
Entry text(std::string key, nlohmann::json dflt, std::string doc);
Entry choice(std::string key, nlohmann::json dflt, std::vector<std::string> choices,
             std::string doc);
Entry reals(std::string key, std::size_t length, nlohmann::json dflt, Range range, std::string unit,
            std::string doc);
Entry real_or_keyword(std::string key, nlohmann::json dflt, std::vector<std::string> keywords,
                      Range range, std::string unit, std::string doc);
Entry table(std::string key, const Section& section, std::string doc);
Entry tables(std::string key, const Section& section, std::size_t min_items, std::string doc);

/// A key allowed by a Variant; `required` makes a key with a default required there, and
/// `range` replaces the entry's range for that variant.
struct VariantKey {
  std::string key{};
  bool required = false;
  std::optional<Range> range{};
};

/// The keys allowed when the discriminator has the value `value` (besides the
/// discriminator itself); keys of the section not listed are errors for this variant.
struct Variant {
  std::string value{};
  std::string doc{};
  std::vector<VariantKey> keys{};
};

struct Section {
  std::string doc{};
  std::vector<Entry> entries{};
  std::string discriminator{};  ///< key of a kEnum entry that selects one of `variants`
  std::vector<Variant> variants{};

  const Entry* find(std::string_view key) const;
  const Variant* variant(std::string_view value) const;
};

/// Fills `object` from a resolved table of `section` (validate_*'s tree): each key present
/// sets its member; keys absent (excluded by the variant) leave theirs as they are. Throws
/// std::logic_error for an entry without a binding or bound to another struct type.
void read_table(const Section& section, const nlohmann::json& table, void* object,
                std::type_index type);
/// The table of `object`: the discriminator, then the keys its variant allows (every key
/// without a discriminator), each from its binding.
nlohmann::json write_table(const Section& section, const void* object, std::type_index type);

template <class T>
void read_table(const Section& section, const nlohmann::json& table, T& object) {
  read_table(section, table, &object, typeid(T));
}
template <class T>
nlohmann::json write_table(const Section& section, const T& object) {
  return write_table(section, &object, typeid(T));
}

namespace detail {
template <class T>
struct is_vector : std::false_type {};
template <class T, class A>
struct is_vector<std::vector<T, A>> : std::true_type {};
/// Members that nlohmann::json converts: numbers, bools, strings, fixed arrays of numbers.
template <class T>
struct is_value : std::bool_constant<std::is_arithmetic_v<T> || std::is_enum_v<T> ||
                                     std::is_same_v<T, std::string>> {};
template <class T, std::size_t N>
struct is_value<std::array<T, N>> : std::true_type {};
}  // namespace detail

template <class S, class M>
Entry& Entry::to(M S::*member) {
  if constexpr (detail::is_value<M>::value) {
    static_assert(!std::is_enum_v<M>, "an enum member is bound with its names (bind_member)");
    if (type == Type::kTable || type == Type::kTableArray)
      throw std::logic_error("schema: table " + key + " bound to a plain value");
    binding = bind_member(
        member, [](const nlohmann::json& v) { return v.get<M>(); },
        [](const M& m) { return nlohmann::json(m); });
  } else if constexpr (detail::is_vector<M>::value) {
    if (type != Type::kTableArray)
      throw std::logic_error("schema: " + key + " bound to a vector but not a table array");
    const Section* sec = section;
    binding = Binding{typeid(S),
                      [member, sec](const nlohmann::json& v, void* o) {
                        M& items = static_cast<S*>(o)->*member;
                        items.clear();
                        for (const nlohmann::json& t : v) read_table(*sec, t, items.emplace_back());
                      },
                      [member, sec](const void* o) -> nlohmann::json {
                        nlohmann::json out = nlohmann::json::array();
                        for (const auto& item : static_cast<const S*>(o)->*member)
                          out.push_back(write_table(*sec, item));
                        return out;
                      }};
  } else {
    if (type != Type::kTable)
      throw std::logic_error("schema: " + key + " bound to a struct but not a table");
    const Section* sec = section;
    binding = Binding{typeid(S),
                      [member, sec](const nlohmann::json& v, void* o) {
                        read_table(*sec, v, static_cast<S*>(o)->*member);
                      },
                      [member, sec](const void* o) -> nlohmann::json {
                        return write_table(*sec, static_cast<const S*>(o)->*member);
                      }};
  }
  return *this;
}

template <class S>
Entry& Entry::to_enclosing() {
  const Section* sec = section;
  binding =
      Binding{typeid(S),
              [sec](const nlohmann::json& v, void* o) { read_table(*sec, v, *static_cast<S*>(o)); },
              [sec](const void* o) -> nlohmann::json {
                return write_table(*sec, *static_cast<const S*>(o));
              }};
  return *this;
}

/// A validated document.
struct Resolved {
  /// Every key allowed at its place, with defaults filled in: floats as JSON floats, a
  /// kFloatOrKeyword as a float or its keyword, absent tables as objects, absent table
  /// arrays as empty arrays. Keys a variant excludes are left out.
  nlohmann::json value;
  /// Line of each key path present in the input ("" is the root), 0 for trees built in code.
  std::map<std::string, int> lines;

  /// Line of `path` or of the nearest enclosing table present in the input.
  int line_of(const std::string& path) const;
};

/// Parses TOML and validates it against `root`. Throws InputError naming `source_name`,
/// the line, the key path (`walls[0].motion.frequency`) and what was expected, for a syntax
/// error, an unknown or inapplicable key, a wrong type, a missing required key, a value out
/// of range, a duplicate unique value, or a reference to a name that does not exist.
Resolved validate_toml_text(const std::string& text, const std::string& source_name,
                            const Section& root);

/// Validates a tree built in code, shaped like the TOML (JSON objects for tables, arrays of
/// objects for table arrays), with the same checks; messages carry line 0.
Resolved validate_tree(const nlohmann::json& tree, const std::string& source_name,
                       const Section& root);

/// TOML text of a tree shaped like the TOML, written by toml++ (round-trip precision).
std::string to_toml_text(const nlohmann::json& tree);

/// Readable listing: per section its heading, doc, and one line per key (type, default,
/// range, unit, doc), then the variants.
std::string describe_text(const Section& root, const std::string& title);
/// Markdown: `# title`, `intro` verbatim, then per section a heading, its doc and a table
/// of its keys, and for a section with variants a table of the keys each variant allows.
std::string describe_markdown(const Section& root, const std::string& title,
                              const std::string& intro);
/// Machine-readable form of the schema: the root section as {"doc", "keys": [...]}, with
/// nested sections under each table entry's "section".
nlohmann::json describe_json(const Section& root);

/// "float", "integer", "array of 2 floats", ... as used in messages and documentation.
std::string type_name(const Entry& entry);

}  // namespace embank::schema
