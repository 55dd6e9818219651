#include "cloud_formats.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <pcl/io/lzf.h>
#include <set>

namespace crease::io {

FormatError::~FormatError() = default;

namespace {

constexpr std::size_t kMaxPointStep = 65536;  // bytes of one point; real layouts use < 2 kB
constexpr std::size_t kMaxFields = 1024;

// A header token as it may appear in a message: printable, at most 40 characters.
std::string shown(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 40)) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 32 && u < 127) out += c;
    else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    }
  }
  if (s.size() > 40) out += "...";
  return out;
}

std::string upper(std::string_view s) {
  std::string u(s);
  for (auto& c : u) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return u;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> t;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) t.push_back(line.substr(i, j - i));
    i = j;
  }
  return t;
}

// Lines of a text region: each call gives the next line without its '\n' (and '\r').
struct LineReader {
  std::string_view text;
  std::size_t pos = 0;
  std::size_t number = 0;
  bool next(std::string_view& line) {
    if (pos >= text.size()) return false;
    std::size_t end = text.find('\n', pos);
    std::size_t stop = end == std::string_view::npos ? text.size() : end;
    line = text.substr(pos, stop - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = end == std::string_view::npos ? text.size() : end + 1;
    ++number;
    return true;
  }
};

// Unsigned decimal, digits only (no sign, no exponent), at most `max`.
bool parse_unsigned(std::string_view s, std::uint64_t max, std::uint64_t& out) {
  if (s.empty() || s.size() > 20) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && out <= max;
}

bool parse_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);  // from_chars takes no '+'
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  if (r.ec == std::errc::result_out_of_range) {  // beyond double: say inf, as strtod does
    out = (s.front() == '-' ? -1 : 1) * std::numeric_limits<double>::infinity();
    return true;
  }
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool valid_type(char type, unsigned size) {
  if (type == 'F') return size == 4 || size == 8;
  if (type == 'I' || type == 'U') return size == 1 || size == 2 || size == 4 || size == 8;
  return false;
}

// Stores a parsed number into the decoded point as the field's own type; false when it does not fit.
bool store(double v, char type, unsigned size, std::uint8_t* out) {
  if (type == 'F') {
    if (size == 4) {
      const float f = static_cast<float>(v);
      std::memcpy(out, &f, 4);
    } else {
      std::memcpy(out, &v, 8);
    }
    return true;
  }
  if (!std::isfinite(v) || v != std::floor(v)) return false;
  if (type == 'U') {
    const double hi = size == 8 ? 18446744073709551615.0 : std::ldexp(1.0, 8 * static_cast<int>(size)) - 1;
    if (v < 0 || v > hi) return false;
    const std::uint64_t u = static_cast<std::uint64_t>(v);
    std::memcpy(out, &u, size);  // little endian: the low bytes first
    return true;
  }
  const double lim = std::ldexp(1.0, 8 * static_cast<int>(size) - 1);
  if (v < -lim || v > lim - 1) return false;
  const std::int64_t i = static_cast<std::int64_t>(v);
  std::memcpy(out, &i, size);
  return true;
}

std::string type_name(char type, unsigned size) { return std::string(1, type) + std::to_string(size); }

std::string_view strip_bom(std::string_view s, std::size_t& skipped) {
  skipped = 0;
  if (s.size() >= 3 && static_cast<unsigned char>(s[0]) == 0xEF && static_cast<unsigned char>(s[1]) == 0xBB &&
      static_cast<unsigned char>(s[2]) == 0xBF) {
    skipped = 3;
    s.remove_prefix(3);
  }
  return s;
}

void check_totals(std::uint64_t points, std::size_t step, const ReadLimits& limits, const char* count_field) {
  if (points > limits.max_points)
    throw FormatError(count_field, std::string(count_field) + " " + std::to_string(points) + " is more points than crease reads (" +
                                       std::to_string(limits.max_points) + "; raise the reader's max_points to read it)");
  if (step > 0 && points > limits.max_body_bytes / step)
    throw FormatError(count_field, std::to_string(points) + " points of " + std::to_string(step) + " bytes would take more than " +
                                       std::to_string(limits.max_body_bytes >> 20) + " MiB");
}

}  // namespace

const CloudField* RawCloud::field(const std::string& name) const {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

float RawCloud::value(std::size_t i, const CloudField& f, unsigned k) const {
  const std::uint8_t* p = data.data() + i * point_step + f.offset + static_cast<std::size_t>(k) * f.size;
  switch (f.type) {
    case 'F':
      if (f.size == 4) { float v; std::memcpy(&v, p, 4); return v; }
      { double v; std::memcpy(&v, p, 8); return static_cast<float>(v); }
    case 'U': {
      std::uint64_t v = 0;
      std::memcpy(&v, p, f.size);
      return static_cast<float>(v);
    }
    case 'I': {
      std::int64_t v = 0;
      std::memcpy(&v, p, f.size);
      const int shift = 64 - 8 * static_cast<int>(f.size);  // sign-extend
      v = static_cast<std::int64_t>(static_cast<std::uint64_t>(v) << shift) >> shift;
      return static_cast<float>(v);
    }
    default: return std::numeric_limits<float>::quiet_NaN();
  }
}

// ---------------------------------------------------------------------------------------------
// PCD

PcdHeader parse_pcd_header(std::string_view head, std::uint64_t file_size, const ReadLimits& limits) {
  std::size_t bom = 0;
  std::string_view text = strip_bom(head, bom);
  LineReader lines{text};
  std::map<std::string, std::vector<std::string_view>> values;
  std::map<std::string, std::size_t> line_of;
  static const std::set<std::string> known = {"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT", "WIDTH",
                                              "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  bool data_seen = false;
  std::string_view line;
  while (!data_seen && lines.next(line)) {
    auto tokens = split(line);
    if (tokens.empty() || tokens[0].front() == '#') continue;
    const std::string key = upper(tokens[0]);
    if (!known.count(key))
      throw FormatError(std::string(tokens[0]), "header line " + std::to_string(lines.number) + ": unknown keyword '" + shown(tokens[0]) +
                                                    "' (a PCD header has VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA)");
    if (values.count(key))
      throw FormatError(key, "header line " + std::to_string(lines.number) + ": " + key + " appears twice (first on line " +
                                 std::to_string(line_of[key]) + ")");
    values[key] = {tokens.begin() + 1, tokens.end()};
    line_of[key] = lines.number;
    data_seen = key == "DATA";
  }
  if (!data_seen) {
    if (head.size() < file_size) throw FormatError("DATA", "no DATA line in the first " + std::to_string(head.size()) + " bytes of the header");
    std::string missing;
    for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS", "DATA"})
      if (!values.count(k)) missing += std::string(missing.empty() ? "" : ", ") + k;
    throw FormatError("DATA", "the header has no " + missing + " line" + (missing.find(',') != std::string::npos ? "s" : "") +
                                  " (not a PCD file?)");
  }
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS"})
    if (!values.count(k)) throw FormatError(k, std::string("the header has no ") + k + " line");
  auto at = [&](const char* k) { return "header line " + std::to_string(line_of[k]) + ": " + k; };

  if (values.count("VERSION")) {
    const auto& v = values["VERSION"];
    static const std::set<std::string_view> versions = {"0.7", ".7", "0.6", ".6", "0.5", ".5"};
    if (v.size() != 1 || !versions.count(v[0]))
      throw FormatError("VERSION", at("VERSION") + " '" + (v.empty() ? std::string() : shown(v[0])) + "' is not a PCD version crease reads (0.5-0.7)");
  }
  PcdHeader h;
  const auto& names = values["FIELDS"];
  if (names.empty()) throw FormatError("FIELDS", at("FIELDS") + " names no field");
  if (names.size() > kMaxFields) throw FormatError("FIELDS", at("FIELDS") + " names " + std::to_string(names.size()) + " fields (at most 1024)");
  std::set<std::string_view> unique;
  for (auto n : names)
    if (n != "_" && !unique.insert(n).second) throw FormatError("FIELDS", at("FIELDS") + " names '" + shown(n) + "' twice");
  const std::size_t nf = names.size();
  auto check_count = [&](const char* k) {
    if (values[k].size() != nf)
      throw FormatError(k, at(k) + " has " + std::to_string(values[k].size()) + " entries for " + std::to_string(nf) + " FIELDS");
  };
  check_count("SIZE");
  check_count("TYPE");
  if (values.count("COUNT")) check_count("COUNT");
  std::size_t offset = 0;
  for (std::size_t k = 0; k < nf; ++k) {
    CloudField f;
    f.name = std::string(names[k]);
    std::uint64_t size = 0, count = 1;
    if (!parse_unsigned(values["SIZE"][k], 8, size) || !(size == 1 || size == 2 || size == 4 || size == 8))
      throw FormatError("SIZE", at("SIZE") + " of field '" + shown(names[k]) + "' is '" + shown(values["SIZE"][k]) + "' (1, 2, 4 or 8)");
    const std::string t = upper(values["TYPE"][k]);
    if (t.size() != 1 || !valid_type(t[0], static_cast<unsigned>(size)))
      throw FormatError("TYPE", at("TYPE") + " of field '" + shown(names[k]) + "' is '" + shown(values["TYPE"][k]) + "' with SIZE " +
                                    std::to_string(size) + " (I or U with 1, 2, 4, 8; F with 4, 8)");
    if (values.count("COUNT") && (!parse_unsigned(values["COUNT"][k], kMaxPointStep, count) || count == 0))
      throw FormatError("COUNT", at("COUNT") + " of field '" + shown(names[k]) + "' is '" + shown(values["COUNT"][k]) + "' (a whole number, 1 to " +
                                     std::to_string(kMaxPointStep) + ")");
    f.type = t[0];
    f.size = static_cast<unsigned>(size);
    f.count = static_cast<unsigned>(count);
    f.offset = offset;
    offset += f.size * static_cast<std::size_t>(f.count);
    if (offset > kMaxPointStep)
      throw FormatError("COUNT", at("COUNT") + ": one point would take more than " + std::to_string(kMaxPointStep) + " bytes");
    h.fields.push_back(f);
  }
  h.point_step = offset;
  std::uint64_t width = 0, height = 0, points = 0;
  const std::uint64_t u32 = std::numeric_limits<std::uint32_t>::max();
  for (auto [k, dst] : {std::pair<const char*, std::uint64_t*>{"WIDTH", &width}, {"HEIGHT", &height}, {"POINTS", &points}}) {
    const auto& v = values[k];
    if (v.size() != 1 || !parse_unsigned(v[0], u32, *dst))
      throw FormatError(k, at(k) + " is '" + (v.empty() ? std::string() : shown(v[0])) + "' (a whole number, 0 to 4294967295)");
  }
  if (width * height != points)
    throw FormatError("POINTS", at("POINTS") + " " + std::to_string(points) + " is not WIDTH x HEIGHT = " + std::to_string(width) + " x " +
                                    std::to_string(height));
  if (points == 0) throw FormatError("POINTS", at("POINTS") + " is 0: the cloud has no points");
  check_totals(points, h.point_step, limits, "POINTS");
  if (values.count("VIEWPOINT")) {
    const auto& v = values["VIEWPOINT"];
    double d;
    bool ok = v.size() == 7;
    for (auto s : v) ok = ok && parse_double(s, d) && std::isfinite(d);
    if (!ok) throw FormatError("VIEWPOINT", at("VIEWPOINT") + " needs 7 finite numbers (tx ty tz qw qx qy qz)");
  }
  const auto& d = values["DATA"];
  const std::string enc = d.size() == 1 ? upper(d[0]) : std::string();
  if (enc == "ASCII") h.encoding = PcdEncoding::ascii;
  else if (enc == "BINARY") h.encoding = PcdEncoding::binary;
  else if (enc == "BINARY_COMPRESSED") h.encoding = PcdEncoding::binary_compressed;
  else throw FormatError("DATA", at("DATA") + " is '" + (d.empty() ? std::string() : shown(d[0])) + "' (ascii, binary or binary_compressed)");
  h.width = static_cast<std::uint32_t>(width);
  h.height = static_cast<std::uint32_t>(height);
  h.points = points;
  h.data_offset = bom + lines.pos;
  const std::uint64_t body = file_size > h.data_offset ? file_size - h.data_offset : 0;
  std::size_t per_point = 0;  // values per point (ascii)
  for (const auto& f : h.fields) per_point += f.count;
  if (h.encoding == PcdEncoding::binary && body < points * h.point_step)
    throw FormatError("DATA", "the binary body is truncated: " + std::to_string(points) + " points x " + std::to_string(h.point_step) +
                                  " bytes = " + std::to_string(points * h.point_step) + " bytes declared, the file holds " + std::to_string(body));
  if (h.encoding == PcdEncoding::ascii && body + 1 < points * per_point * 2)
    throw FormatError("DATA", "the ascii body is truncated: " + std::to_string(points) + " points declared, the file holds " +
                                  std::to_string(body) + " bytes after the header");
  if (h.encoding == PcdEncoding::binary_compressed && body < 8)
    throw FormatError("DATA", "the binary_compressed body is truncated: it has no size words");
  return h;
}

RawCloud decode_pcd_body(const PcdHeader& h, std::string_view body, const ReadLimits& limits) {
  check_totals(h.points, h.point_step, limits, "POINTS");
  RawCloud c;
  c.fields = h.fields;
  c.point_step = h.point_step;
  c.width = h.width;
  c.height = h.height;
  const std::size_t bytes = h.points * h.point_step;
  switch (h.encoding) {
    case PcdEncoding::binary: {
      if (body.size() < bytes) throw FormatError("DATA", "the binary body is truncated: " + std::to_string(bytes) + " bytes declared, " +
                                                             std::to_string(body.size()) + " present");
      c.data.assign(body.begin(), body.begin() + static_cast<std::ptrdiff_t>(bytes));
      return c;
    }
    case PcdEncoding::binary_compressed: {
      if (body.size() < 8) throw FormatError("DATA", "the binary_compressed body is truncated: it has no size words");
      std::uint32_t compressed = 0, uncompressed = 0;
      std::memcpy(&compressed, body.data(), 4);
      std::memcpy(&uncompressed, body.data() + 4, 4);
      if (uncompressed != bytes)
        throw FormatError("DATA", "the binary_compressed body unpacks to " + std::to_string(uncompressed) + " bytes, but " +
                                      std::to_string(h.points) + " points x " + std::to_string(h.point_step) + " bytes = " +
                                      std::to_string(bytes));
      if (compressed == 0 || compressed > body.size() - 8)
        throw FormatError("DATA", "the binary_compressed body declares " + std::to_string(compressed) + " compressed bytes, the file holds " +
                                      std::to_string(body.size() - 8));
      // LZF expands at most 264 bytes per 3-byte back-reference: a larger claim is a damaged body.
      if (static_cast<std::uint64_t>(uncompressed) > 88ull * compressed + 264)
        throw FormatError("DATA", "the binary_compressed body claims " + std::to_string(uncompressed) + " bytes from " + std::to_string(compressed) +
                                      " compressed ones, more than LZF can expand");
      std::vector<std::uint8_t> soa(bytes);
      const unsigned got = pcl::lzfDecompress(body.data() + 8, compressed, soa.data(), uncompressed);
      if (got != uncompressed)
        throw FormatError("DATA", "the binary_compressed body is damaged: LZF decompression gave " + std::to_string(got) + " of " +
                                      std::to_string(uncompressed) + " bytes");
      // PCL stores it field by field (all x, then all y, ...); put each point back together.
      c.data.resize(bytes);
      std::size_t block = 0;
      for (const auto& f : c.fields) {
        const std::size_t fs = f.size * static_cast<std::size_t>(f.count);
        for (std::size_t i = 0; i < h.points; ++i) std::memcpy(c.data.data() + i * c.point_step + f.offset, soa.data() + block + i * fs, fs);
        block += fs * h.points;
      }
      return c;
    }
    case PcdEncoding::ascii: {
      c.data.resize(bytes);
      LineReader lines{body};
      std::string_view line;
      std::size_t per_point = 0;
      for (const auto& f : c.fields) per_point += f.count;
      std::uint64_t i = 0;
      while (i < h.points && lines.next(line)) {
        auto tokens = split(line);
        if (tokens.empty()) continue;
        if (tokens.size() != per_point)
          throw FormatError("DATA", "ascii body line " + std::to_string(lines.number) + " has " + std::to_string(tokens.size()) +
                                        " values, the header declares " + std::to_string(per_point) + " per point");
        std::size_t t = 0;
        std::uint8_t* out = c.data.data() + i * c.point_step;
        for (const auto& f : c.fields)
          for (unsigned k = 0; k < f.count; ++k, ++t) {
            double v;
            if (!parse_double(tokens[t], v) || !store(v, f.type, f.size, out + f.offset + k * f.size))
              throw FormatError("DATA", "ascii body line " + std::to_string(lines.number) + ": '" + shown(tokens[t]) + "' is not a " +
                                            type_name(f.type, f.size) + " value for field '" + shown(f.name) + "'");
          }
        ++i;
      }
      if (i < h.points)
        throw FormatError("DATA", "the ascii body is truncated: the header declares " + std::to_string(h.points) + " points, the body holds " +
                                      std::to_string(i));
      return c;
    }
  }
  throw FormatError("DATA", "unknown encoding");
}

RawCloud decode_pcd(std::string_view file, const ReadLimits& limits) {
  const PcdHeader h = parse_pcd_header(file.substr(0, 65536), file.size(), limits);
  return decode_pcd_body(h, file.substr(std::min(h.data_offset, file.size())), limits);
}

// ---------------------------------------------------------------------------------------------
// PLY

namespace {
bool ply_type(std::string_view s, char& type, unsigned& size) {
  static const std::map<std::string_view, std::pair<char, unsigned>> types = {
      {"char", {'I', 1}},   {"int8", {'I', 1}},    {"uchar", {'U', 1}}, {"uint8", {'U', 1}},   {"short", {'I', 2}},
      {"int16", {'I', 2}},  {"ushort", {'U', 2}},  {"uint16", {'U', 2}}, {"int", {'I', 4}},    {"int32", {'I', 4}},
      {"uint", {'U', 4}},   {"uint32", {'U', 4}},  {"float", {'F', 4}}, {"float32", {'F', 4}}, {"double", {'F', 8}},
      {"float64", {'F', 8}}};
  auto it = types.find(s);
  if (it == types.end()) return false;
  type = it->second.first;
  size = it->second.second;
  return true;
}

// Reads one binary scalar at `p` (file byte order) as a number; the caller checked the bounds.
double read_scalar(const std::uint8_t* p, char type, unsigned size, bool big_endian) {
  std::uint8_t b[8];
  for (unsigned k = 0; k < size; ++k) b[k] = p[big_endian ? size - 1 - k : k];
  if (type == 'F') {
    if (size == 4) { float f; std::memcpy(&f, b, 4); return f; }
    double d; std::memcpy(&d, b, 8); return d;
  }
  std::uint64_t u = 0;
  std::memcpy(&u, b, size);
  if (type == 'U') return static_cast<double>(u);
  const int shift = 64 - 8 * static_cast<int>(size);
  return static_cast<double>(static_cast<std::int64_t>(u << shift) >> shift);
}
}  // namespace

PlyHeader parse_ply_header(std::string_view head, std::uint64_t file_size, const ReadLimits& limits) {
  std::size_t bom = 0;
  std::string_view text = strip_bom(head, bom);
  LineReader lines{text};
  std::string_view line;
  if (!lines.next(line) || line != "ply") throw FormatError("ply", "it does not start with the line 'ply' (not a PLY file?)");
  PlyHeader h;
  bool format_seen = false, end_seen = false;
  std::set<std::string> element_names;
  while (!end_seen && lines.next(line)) {
    auto t = split(line);
    const std::string where = "header line " + std::to_string(lines.number) + ": ";
    if (t.empty()) continue;
    if (t[0] == "comment") continue;
    if (t[0] == "obj_info") {
      std::uint64_t v = 0;
      if (t.size() == 3 && (t[1] == "num_cols" || t[1] == "num_rows") && parse_unsigned(t[2], std::numeric_limits<std::uint32_t>::max(), v))
        (t[1] == "num_cols" ? h.num_cols : h.num_rows) = static_cast<std::uint32_t>(v);
      continue;
    }
    if (t[0] == "format") {
      if (format_seen) throw FormatError("format", where + "a second 'format' line");
      if (t.size() != 3 || t[2] != "1.0") throw FormatError("format", where + "'format' needs an encoding and version 1.0");
      if (t[1] == "ascii") h.encoding = PlyEncoding::ascii;
      else if (t[1] == "binary_little_endian") h.encoding = PlyEncoding::binary_little_endian;
      else if (t[1] == "binary_big_endian") h.encoding = PlyEncoding::binary_big_endian;
      else throw FormatError("format", where + "unknown encoding '" + shown(t[1]) + "' (ascii, binary_little_endian, binary_big_endian)");
      format_seen = true;
    } else if (t[0] == "element") {
      PlyElement e;
      if (t.size() != 3 || !parse_unsigned(t[2], std::numeric_limits<std::uint32_t>::max(), e.count))
        throw FormatError("element", where + "'element' needs a name and a count (0 to 4294967295)");
      e.name = std::string(t[1]);
      if (!element_names.insert(e.name).second) throw FormatError("element", where + "element '" + shown(e.name) + "' declared twice");
      h.elements.push_back(e);
    } else if (t[0] == "property") {
      if (h.elements.empty()) throw FormatError("property", where + "a property before any element");
      PlyProperty p;
      bool ok;
      if (t.size() >= 2 && t[1] == "list") {
        p.is_list = true;
        ok = t.size() == 5 && ply_type(t[2], p.count_type, p.count_size) && p.count_type != 'F' && ply_type(t[3], p.type, p.size);
        if (ok) p.name = std::string(t[4]);
      } else {
        ok = t.size() == 3 && ply_type(t[1], p.type, p.size);
        if (ok) p.name = std::string(t[2]);
      }
      if (!ok) throw FormatError("property", where + "'" + shown(line) + "' is not 'property TYPE NAME' or 'property list INT_TYPE TYPE NAME'");
      for (const auto& q : h.elements.back().properties)
        if (q.name == p.name) throw FormatError("property", where + "property '" + shown(p.name) + "' declared twice");
      if (h.elements.back().properties.size() >= kMaxFields) throw FormatError("property", where + "more than 1024 properties");
      h.elements.back().properties.push_back(p);
    } else if (t[0] == "end_header") {
      end_seen = true;
    } else {
      throw FormatError(std::string(t[0]), where + "unknown keyword '" + shown(t[0]) + "'");
    }
  }
  if (!end_seen) throw FormatError("end_header", "the header has no end_header line" + std::string(head.size() < file_size ? " in its first 64 KiB" : ""));
  if (!format_seen) throw FormatError("format", "the header has no 'format' line");
  h.vertex_element = h.elements.size();
  for (std::size_t k = 0; k < h.elements.size(); ++k)
    if (h.elements[k].name == "vertex") h.vertex_element = k;
  if (h.vertex_element == h.elements.size()) throw FormatError("element", "the header declares no 'element vertex'");
  const PlyElement& v = h.elements[h.vertex_element];
  std::size_t step = 0;
  for (const auto& p : v.properties) {
    if (p.is_list) throw FormatError("property", "vertex property '" + shown(p.name) + "' is a list; crease reads scalar vertex properties only");
    step += p.size;
  }
  if (v.count == 0) throw FormatError("element", "element vertex has 0 vertices: the cloud has no points");
  check_totals(v.count, step, limits, "element vertex");
  h.data_offset = bom + lines.pos;
  if (h.encoding != PlyEncoding::ascii) {
    // The least the body can hold: the vertices, and each earlier element's scalars (a list
    // takes at least its length word).
    const std::uint64_t body = file_size > h.data_offset ? file_size - h.data_offset : 0;
    std::uint64_t need = v.count * step;
    for (std::size_t k = 0; k < h.vertex_element && need <= body; ++k) {
      std::uint64_t s = 0;
      for (const auto& p : h.elements[k].properties) s += p.is_list ? p.count_size : p.size;
      need = s > 0 && h.elements[k].count > body / s ? body + 1 : need + s * h.elements[k].count;
    }
    if (body < need)
      throw FormatError("element vertex", "the binary body is truncated: it needs at least " + std::to_string(need) + " bytes, the file holds " +
                                              std::to_string(body));
  }
  return h;
}

namespace {
// Walks a PLY body element by element. Earlier elements are skipped; a list property's length
// word is read and bounds-checked before its items are skipped.
struct PlyBody {
  const PlyHeader& h;
  std::string_view body;
  bool ascii, big;
  LineReader lines{};
  std::size_t pos = 0;  // binary
  PlyBody(const PlyHeader& header, std::string_view b)
      : h(header), body(b), ascii(header.encoding == PlyEncoding::ascii), big(header.encoding == PlyEncoding::binary_big_endian) {
    lines.text = b;
  }
  [[noreturn]] void ends_inside(const PlyElement& e) const {
    throw FormatError("element " + e.name, std::string("the ") + (ascii ? "ascii" : "binary") + " body ends inside element '" + shown(e.name) + "'");
  }
  void need(std::size_t n, const PlyElement& e) const {
    if (n > body.size() - pos) ends_inside(e);
  }
  // The next non-empty ascii line's values.
  std::vector<std::string_view> values(const PlyElement& e) {
    std::string_view line;
    while (lines.next(line)) {
      auto t = split(line);
      if (!t.empty()) return t;
    }
    ends_inside(e);
  }
  void skip(const PlyElement& e) {
    if (e.properties.empty()) return;
    for (std::uint64_t n = 0; n < e.count; ++n) {
      if (ascii) {
        values(e);
        continue;
      }
      for (const auto& q : e.properties) {
        if (!q.is_list) {
          need(q.size, e);
          pos += q.size;
          continue;
        }
        need(q.count_size, e);
        const double items = read_scalar(reinterpret_cast<const std::uint8_t*>(body.data()) + pos, q.count_type, q.count_size, big);
        pos += q.count_size;
        if (items < 0 || items * q.size > static_cast<double>(body.size() - pos)) ends_inside(e);
        pos += static_cast<std::size_t>(items) * q.size;
      }
    }
  }
};
}  // namespace

RawCloud decode_ply_body(const PlyHeader& h, std::string_view body, const ReadLimits& limits) {
  const PlyElement& v = h.elements.at(h.vertex_element);
  RawCloud c;
  std::size_t offset = 0;
  for (const auto& p : v.properties) {
    CloudField f;
    f.name = p.name;
    f.type = p.type;
    f.size = p.size;
    f.offset = offset;
    offset += p.size;
    c.fields.push_back(f);
  }
  c.point_step = offset;
  check_totals(v.count, c.point_step, limits, "element vertex");
  c.width = static_cast<std::uint32_t>(v.count);
  c.height = 1;
  c.data.resize(v.count * c.point_step);
  PlyBody in(h, body);
  for (std::size_t k = 0; k < h.vertex_element; ++k) in.skip(h.elements[k]);
  if (in.ascii) {
    for (std::uint64_t i = 0; i < v.count; ++i) {
      if (in.lines.pos >= body.size())
        throw FormatError("element vertex", "the ascii body is truncated: " + std::to_string(v.count) + " vertices declared, " +
                                                std::to_string(i) + " present");
      auto t = in.values(v);
      if (t.size() != v.properties.size())
        throw FormatError("element vertex", "ascii body line " + std::to_string(in.lines.number) + " has " + std::to_string(t.size()) +
                                                " values, element vertex has " + std::to_string(v.properties.size()) + " properties");
      std::uint8_t* out = c.data.data() + i * c.point_step;
      for (std::size_t k = 0; k < t.size(); ++k) {
        double d;
        const auto& f = c.fields[k];
        if (!parse_double(t[k], d) || !store(d, f.type, f.size, out + f.offset))
          throw FormatError("element vertex", "ascii body line " + std::to_string(in.lines.number) + ": '" + shown(t[k]) + "' is not a " +
                                                  type_name(f.type, f.size) + " value for property '" + shown(f.name) + "'");
      }
    }
  } else {
    const auto* p = reinterpret_cast<const std::uint8_t*>(body.data());
    in.need(v.count * c.point_step, v);
    for (std::uint64_t i = 0; i < v.count; ++i)
      for (const auto& f : c.fields) {
        std::uint8_t* out = c.data.data() + i * c.point_step + f.offset;
        if (in.big)
          for (unsigned k = 0; k < f.size; ++k) out[k] = p[in.pos + f.size - 1 - k];
        else
          std::memcpy(out, p + in.pos, f.size);
        in.pos += f.size;
      }
  }
  // An organised cloud as PCL writes it: only the valid vertices, then a `range_grid` element
  // with one list per pixel (row-major) holding the index of its vertex, or nothing.
  const std::uint64_t cells = static_cast<std::uint64_t>(h.num_cols) * h.num_rows;
  std::size_t grid = h.elements.size();
  for (std::size_t k = h.vertex_element + 1; k < h.elements.size(); ++k)
    if (h.elements[k].name == "range_grid") grid = k;
  if (cells > 0 && grid < h.elements.size() && h.elements[grid].count == cells && h.elements[grid].properties.size() == 1 &&
      h.elements[grid].properties[0].is_list) {
    check_totals(cells, c.point_step, limits, "element range_grid");
    for (std::size_t k = h.vertex_element + 1; k < grid; ++k) in.skip(h.elements[k]);
    const PlyElement& g = h.elements[grid];
    const PlyProperty& q = g.properties[0];
    c.index.assign(cells, -1);
    for (std::uint64_t cell = 0; cell < cells; ++cell) {
      std::vector<double> items;
      if (in.ascii) {
        auto t = in.values(g);
        double n;
        if (!parse_double(t[0], n) || n < 0 || n + 1 != static_cast<double>(t.size()))
          throw FormatError("element range_grid", "ascii body line " + std::to_string(in.lines.number) + ": a range_grid list whose length is wrong");
        for (std::size_t k = 1; k < t.size(); ++k) {
          double d;
          if (!parse_double(t[k], d)) throw FormatError("element range_grid", "ascii body line " + std::to_string(in.lines.number) + ": not an index");
          items.push_back(d);
        }
      } else {
        in.need(q.count_size, g);
        const auto* p = reinterpret_cast<const std::uint8_t*>(body.data());
        const double n = read_scalar(p + in.pos, q.count_type, q.count_size, in.big);
        in.pos += q.count_size;
        if (n < 0 || n * q.size > static_cast<double>(body.size() - in.pos)) in.ends_inside(g);
        for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k, in.pos += q.size) items.push_back(read_scalar(p + in.pos, q.type, q.size, in.big));
      }
      if (!items.empty()) {
        if (!(items[0] >= 0 && items[0] < static_cast<double>(v.count)))
          throw FormatError("element range_grid", "range_grid cell " + std::to_string(cell) + " names vertex " + std::to_string(items[0]) +
                                                      " of " + std::to_string(v.count));
        c.index[cell] = static_cast<std::int64_t>(items[0]);
      }
    }
    c.width = h.num_cols;
    c.height = h.num_rows;
  } else if (cells == v.count) {  // organised, every pixel written
    c.width = h.num_cols;
    c.height = h.num_rows;
  }
  return c;
}

RawCloud decode_ply(std::string_view file, const ReadLimits& limits) {
  const PlyHeader h = parse_ply_header(file.substr(0, 65536), file.size(), limits);
  return decode_ply_body(h, file.substr(std::min(h.data_offset, file.size())), limits);
}

}  // namespace crease::io
