#pragma once
// Internal to seismic/: what the record readers share (io_common.cpp), and the readers of
// each format (io_peer.cpp, io_knet.cpp, io_cosmos.cpp, io_smc.cpp, io_text.cpp) for the
// format detection and dispatch in io.cpp. Every malformed input is an InputError naming the
// file and the line.

#include <array>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <string_view>
#include <vector>

#include "embank/seismic/io.h"
#include "embank/seismic/record.h"

namespace embank::seismic::detail {

namespace fs = std::filesystem;

inline constexpr double kGalToMps2 = 0.01;
inline constexpr std::regex::flag_type kIcase = std::regex::ECMAScript | std::regex::icase;
/// A decimal number as Fortran and C write it: "-.1259993E-02", "4096", "0.005", "1.7E+38".
inline constexpr const char* kNum = R"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][-+]?\d+)?)";

/// Throws the InputError of a malformed file: `file`, its `line` (0: the whole file), `what`.
[[noreturn]] void fail(const std::string& file, int line, const std::string& what);

/// "%.6g", for messages.
std::string fmt_g(double v);

// ------------------------------------------------------------------------------------------
// The file as lines.

struct TextFile {
  std::string name;  // the path as given, for messages
  fs::path path;
  std::unique_ptr<std::string> content;  // heap-held so that `lines` survive moves
  std::vector<std::string_view> lines;   // line k of the file is lines[k - 1], no end of line
  int count() const { return static_cast<int>(lines.size()); }
  std::string_view line(int number) const { return lines[static_cast<std::size_t>(number - 1)]; }
};

/// Reads the whole file (a UTF-8 byte-order mark dropped; lines end at "\n", "\r\n" or a
/// lone "\r"). InputError for a missing file, a directory or one that cannot be opened.
TextFile load(const fs::path& file);

// ------------------------------------------------------------------------------------------
// Small text helpers.

std::string_view trim(std::string_view s);
std::string lower(std::string_view s);
std::string upper(std::string_view s);
/// Trimmed, with every run of white space inside as one ' '.
std::string collapse_spaces(std::string_view s);
bool is_blank(std::string_view s);
/// The fields of `s` separated by white space, ',' or ';' (empty fields dropped).
std::vector<std::string_view> split_fields(std::string_view s);
/// Comment lines of plain text: '#', '%' or "//" first.
bool is_comment(std::string_view s);

/// The whole token as one number.
std::optional<double> parse_number(std::string_view tok);
std::optional<long> parse_integer(std::string_view tok);

/// A count written in a header (number of values, lines, ...).
std::size_t to_count(const std::string& text, const std::string& file, int line);

/// Appends every number of the line to `out`. With `glued`, two Fortran fixed-width fields
/// may touch where the second starts with its sign ("3.7428E-2-2.8797E-2"). Returns the
/// first token that is not a number, or nullopt.
std::optional<std::string> scan_numbers(std::string_view s, std::vector<double>& out, bool glued);

/// Fixed-width fields: field k covers columns [k w, (k+1) w). A blank or missing field is
/// nullopt; anything else must be a number.
std::vector<std::optional<double>> fixed_fields(std::string_view line, int width, int count,
                                                const std::string& file, int number);

bool search(std::string_view text, const std::regex& re, std::cmatch& m);
bool contains_icase(std::string_view text, std::string_view what);

// ------------------------------------------------------------------------------------------
// Units and header patterns shared by the readers.

/// The first acceleration unit stated in free text: "(g)", "[g]", "g's", "units of g", "in g",
/// "gal", "cm/s2", "cm/sec/sec", "m/s2", "m/s^2"... nullopt when none is stated.
std::optional<AccelUnit> detect_unit(std::string_view text);

struct NptsDt {
  long npts = 0;
  double dt = 0.0;
};

/// NPTS and DT of a PEER-style line, by pattern: "NPTS=  4000, DT= .01000 SEC",
/// "NPTS=   4096, DT=   .0100 SEC,", "DT= .0100 SEC, NPTS= 4096", "4096    0.0100    NPTS, DT".
std::optional<NptsDt> parse_npts_dt(std::string_view line);

/// Scale factor from a physical unit name to SI for velocity and displacement files; sets
/// `name` to embank's name of the unit.
std::optional<double> kinematic_unit_factor(Quantity q, std::string_view unit_text,
                                            std::string& name);

/// Sets the file unit of an acceleration record and its name.
void set_accel_unit(RecordMetadata& meta, AccelUnit unit);

/// Multiplies every value by `factor`.
void convert(std::vector<double>& v, double factor);

/// The factor to m/s2 of an acceleration record's unit: the user's `opt.unit` if given, else
/// `stated`; sets it as the file unit in `meta`.
double accel_factor(RecordMetadata& meta, std::optional<AccelUnit> stated, const ReadOptions& opt);

/// Throws unless `have` values match NPTS = `npts` (stated at `npts_line`): a truncated file
/// (at `last_line`) or values past NPTS (the first at `extra_line`).
void check_count(const std::string& file, std::size_t have, long npts, int npts_line, int last_line,
                 int extra_line);

/// Reads numbers from lines [first, last] in reading order, remembering the line on which
/// value `mark` (0-based) appears.
struct Values {
  std::vector<double> v;
  int last_line = 0;
  int mark_line = 0;
};

Values read_values(const TextFile& f, int first, int last, bool glued, std::size_t mark);

// ------------------------------------------------------------------------------------------
// The readers, one per format: the file already loaded, `opt` as given to read_record.

/// PEER NGA .AT2 / .VT2 / .DT2 (io_peer.cpp).
Record read_peer(const TextFile& f, const ReadOptions& opt);

/// K-NET / KiK-net ASCII, one component per file (io_knet.cpp).
Record read_knet(const TextFile& f, const ReadOptions& opt);

/// The component extensions of a K-NET / KiK-net set, upper case.
inline constexpr std::array<const char*, 9> kKnetComponents{"NS",  "EW",  "UD",  "NS1", "EW1",
                                                            "UD1", "NS2", "EW2", "UD2"};

/// ".NS1" -> "NS1".
std::string extension_upper(const fs::path& p);

/// Whether an upper-case extension (extension_upper) is one of kKnetComponents.
bool is_knet_component(const std::string& ext_upper);

/// The file of the same K-NET / KiK-net set holding `component` (extension in upper or lower
/// case), if it exists.
std::optional<fs::path> knet_sibling(const fs::path& file, const std::string& component);

/// USGS SMC (io_smc.cpp).
Record read_smc(const TextFile& f, const ReadOptions& opt);

/// COSMOS V1/V2: the channel `opt.component` names (orientation or channel number), else the
/// first (io_cosmos.cpp).
Record read_cosmos(const TextFile& f, const ReadOptions& opt);

/// COSMOS V1/V2: every channel of the file, in file order.
std::vector<Record> read_cosmos_channels(const TextFile& f, const ReadOptions& opt);

/// Plain text and CSV, including embank's own text (write_record); `format` is "text" or
/// "csv" (io_text.cpp).
Record read_text(const TextFile& f, const ReadOptions& opt, const std::string& format);

}  // namespace embank::seismic::detail
