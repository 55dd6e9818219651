#pragma once
// Strict readers for the two point-cloud formats crease accepts (PCD v0.5-0.7, PLY 1.0).
//
// Why not pcl::PCDReader / pcl::PLYReader: the packaged PCL 1.13 readers crash (null reads,
// SIGSEGV), hang, or throw std::bad_alloc on malformed headers and bodies; a mutation fuzzer
// found 17 such files in 300 (issue #10). These readers check the whole header first, bound
// what it can make us allocate, then decode the body with every read bounds-checked. The LZF
// decompressor of binary_compressed PCD is still PCL's (pcl::lzfDecompress, bounds-checked).
//
// Everything works on bytes in memory, so the libFuzzer harnesses call the same code as the file
// reader; a refusal is a FormatError naming the header field (or body line) that is wrong.
#include <crease/error.hpp>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace crease::io {

/// What a header may make a reader allocate. Defaults fit every real sensor frame (a PicoFlexx
/// frame is 38 304 points, a 640x480 one 307 200) and large fused models.
struct ReadLimits {
  std::uint64_t max_points = 8'388'608;         // 2^23
  std::uint64_t max_body_bytes = 1ull << 30;    // decoded body, 1 GiB
};

/// A malformed file: `field` is the header keyword or body part that is wrong.
class FormatError : public InputError {
 public:
  FormatError(std::string field, const std::string& what) : InputError(what), field_(std::move(field)) {}
  ~FormatError() override;
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// One field of a point, as stored: type 'I' (signed), 'U' (unsigned) or 'F' (float).
struct CloudField {
  std::string name;
  char type = 'F';
  unsigned size = 4;   // bytes of one element
  unsigned count = 1;  // elements
  std::size_t offset = 0;  // in the decoded point
};

/// A decoded cloud: points packed one after the other (point_step bytes each), native endian.
struct RawCloud {
  std::vector<CloudField> fields;
  std::size_t point_step = 0;
  std::uint32_t width = 0, height = 0;
  std::vector<std::uint8_t> data;
  /// When not empty (an organised PLY that stores only its valid points): for each of the
  /// width x height pixels, the row of `data` it holds, or -1 for an invalid pixel.
  std::vector<std::int64_t> index;
  std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }
  const CloudField* field(const std::string& name) const;
  /// Element k of `f` of point i as a float (NaN for types that do not fit).
  float value(std::size_t i, const CloudField& f, unsigned k = 0) const;
};

enum class PcdEncoding { ascii, binary, binary_compressed };

struct PcdHeader {
  std::vector<CloudField> fields;
  std::size_t point_step = 0;
  std::uint32_t width = 0, height = 0;
  std::uint64_t points = 0;
  PcdEncoding encoding = PcdEncoding::ascii;
  std::size_t data_offset = 0;  // first body byte
};

/// Parses and checks a PCD header. `head` holds the file's first bytes (at least up to the DATA
/// line; 64 KiB is always enough), `file_size` the whole file's size.
PcdHeader parse_pcd_header(std::string_view head, std::uint64_t file_size, const ReadLimits& limits = {});
/// Decodes the body that follows the header (`body` starts at data_offset).
RawCloud decode_pcd_body(const PcdHeader& h, std::string_view body, const ReadLimits& limits = {});

struct PlyProperty {
  std::string name;
  char type = 'F';
  unsigned size = 4;
  bool is_list = false;
  char count_type = 'U';
  unsigned count_size = 1;
};
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};
enum class PlyEncoding { ascii, binary_little_endian, binary_big_endian };
struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::ascii;
  std::vector<PlyElement> elements;
  std::size_t vertex_element = 0;
  std::uint32_t num_cols = 0, num_rows = 0;  // obj_info num_cols / num_rows (PCL, organised)
  std::size_t data_offset = 0;
};

PlyHeader parse_ply_header(std::string_view head, std::uint64_t file_size, const ReadLimits& limits = {});
RawCloud decode_ply_body(const PlyHeader& h, std::string_view body, const ReadLimits& limits = {});

/// The whole file in memory: header then body (what the fuzzers call).
RawCloud decode_pcd(std::string_view file, const ReadLimits& limits = {});
RawCloud decode_ply(std::string_view file, const ReadLimits& limits = {});

}  // namespace crease::io
