// The PCD (PCL's "PCD file format" page, v0.7) and PLY (Turk's PLY format,
// 1994) subsets the report needs: a header of text lines, then the points
// as ASCII or as fixed-size binary records. Everything is bounds-checked
// against the file's size before it is read, so a hostile header cannot
// make the reader allocate more than the file holds.
#include "map_cloud.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

#include "omnimapper/io/line_source.h"

namespace omnimapper::report::detail {

namespace {

using core::Result;
using core::Status;
using Points = std::vector<Eigen::Vector3d>;

// One scalar column of a binary record.
struct Field {
  std::string name;
  char type = 'F';        // PCD: F (float), I (signed), U (unsigned)
  std::size_t size = 4;   // bytes
  std::size_t count = 1;  // values per point
  std::size_t offset = 0;
};

bool hostLittleEndian() {
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// The T stored in the first sizeof(T) bytes of b.
template <typename T>
double loadAs(const unsigned char* b) {
  T v;
  std::memcpy(&v, b, sizeof(T));
  return static_cast<double>(v);
}

// One value of a field: the size picks the width, the type (F, I, U) the kind.
template <typename T1, typename T2, typename T4, typename T8>
double loadSized(const unsigned char* b, std::size_t size) {
  switch (size) {
    case 1:
      return loadAs<T1>(b);
    case 2:
      return loadAs<T2>(b);
    case 4:
      return loadAs<T4>(b);
    default:
      return loadAs<T8>(b);
  }
}

double scalarAt(const char* p, const Field& f, bool swap) {
  unsigned char b[8];
  std::memcpy(b, p, f.size);
  if (swap) {
    for (std::size_t i = 0; i < f.size / 2; ++i) std::swap(b[i], b[f.size - 1 - i]);
  }
  if (f.type == 'F') return f.size == 4 ? loadAs<float>(b) : loadAs<double>(b);
  if (f.type == 'I') {
    return loadSized<std::int8_t, std::int16_t, std::int32_t, std::int64_t>(b, f.size);
  }
  return loadSized<std::uint8_t, std::uint16_t, std::uint32_t, std::uint64_t>(b, f.size);
}

bool validSize(char type, std::size_t size) {
  if (type == 'F') return size == 4 || size == 8;
  return size == 1 || size == 2 || size == 4 || size == 8;
}

// Index of x, y and z in `fields` (count 1 each), or an error.
Status xyzIndex(const std::vector<Field>& fields, const std::string& file, int idx[3]) {
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    idx[a] = -1;
    for (std::size_t k = 0; k < fields.size(); ++k) {
      if (fields[k].name == names[a]) idx[a] = static_cast<int>(k);
    }
    if (idx[a] < 0) return Status::Error(file + ": no '" + names[a] + "' field");
  }
  return Status::Ok();
}

void keepFinite(Points& out, double x, double y, double z) {
  if (std::isfinite(x) && std::isfinite(y) && std::isfinite(z)) out.emplace_back(x, y, z);
}

// Binary records of `stride` bytes from `body` (`n` of them, already checked to fit).
Points readBinary(const char* body, std::size_t n, std::size_t stride,
                  const std::vector<Field>& fields, const int idx[3], bool swap) {
  Points out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const char* rec = body + i * stride;
    keepFinite(out, scalarAt(rec + fields[idx[0]].offset, fields[idx[0]], swap),
               scalarAt(rec + fields[idx[1]].offset, fields[idx[1]], swap),
               scalarAt(rec + fields[idx[2]].offset, fields[idx[2]], swap));
  }
  return out;
}

// ASCII records: one point per line, `columns` values, x/y/z at the columns of idx.
Result<Points> readAscii(const std::string& text, std::size_t start, std::size_t n,
                         std::size_t columns, const int column_of[3], const std::string& file) {
  Points out;
  std::istringstream in(text.substr(start));
  std::string line;
  std::size_t read = 0;
  while (read < n && std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream values(line);
    double v[3] = {0, 0, 0};
    for (std::size_t c = 0; c < columns; ++c) {
      std::string token;
      if (!(values >> token)) {
        return Status::Error(file + ": point " + std::to_string(read + 1) + " has " +
                             std::to_string(c) + " values, expected " + std::to_string(columns));
      }
      for (int a = 0; a < 3; ++a) {
        if (static_cast<std::size_t>(column_of[a]) != c) continue;
        char* end = nullptr;
        v[a] = std::strtod(token.c_str(), &end);
        if (end == token.c_str() || *end != '\0') {
          return Status::Error(file + ": point " + std::to_string(read + 1) + ": '" + token +
                               "' is not a number");
        }
      }
    }
    keepFinite(out, v[0], v[1], v[2]);
    ++read;
  }
  if (read < n) {
    return Status::Error(file + ": the header declares " + std::to_string(n) +
                         " points, the file holds " + std::to_string(read));
  }
  return out;
}

Status tooShort(const std::string& file, std::size_t n, std::size_t stride, std::size_t have) {
  return Status::Error(file + ": the header declares " + std::to_string(n) + " points (" +
                       std::to_string(n * stride) + " bytes), but the file has only " +
                       std::to_string(have) + " bytes of point data");
}

bool parseCount(const std::string& word, std::size_t& out) {
  if (word.empty() || word.find_first_not_of("0123456789") != std::string::npos ||
      word.size() > 15) {
    return false;
  }
  out = std::stoull(word);
  return true;
}

Result<Points> readPcd(const std::string& text, const std::string& file) {
  std::vector<Field> fields;
  std::vector<std::size_t> sizes, counts;
  std::vector<char> types;
  std::size_t points = 0, width = 0, height = 1;
  bool have_points = false;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) break;
    std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    std::vector<std::string> rest;
    for (std::string w; words >> w;) rest.push_back(w);
    const auto counts_of = [&](std::vector<std::size_t>& out) {
      for (const std::string& w : rest) {
        std::size_t v = 0;
        if (!parseCount(w, v)) return false;
        out.push_back(v);
      }
      return true;
    };
    if (key == "FIELDS") {
      for (const std::string& w : rest) fields.push_back(Field{w});
    } else if (key == "SIZE") {
      if (!counts_of(sizes)) return Status::Error(file + ": malformed SIZE line '" + line + "'");
    } else if (key == "COUNT") {
      if (!counts_of(counts)) return Status::Error(file + ": malformed COUNT line '" + line + "'");
    } else if (key == "TYPE") {
      for (const std::string& w : rest) types.push_back(w.size() == 1 ? w[0] : '?');
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::size_t v = 0;
      if (rest.size() != 1 || !parseCount(rest[0], v)) {
        return Status::Error(file + ": malformed " + key + " line '" + line + "'");
      }
      (key == "WIDTH" ? width : key == "HEIGHT" ? height : points) = v;
      if (key == "POINTS") have_points = true;
    } else if (key == "DATA") {
      const std::string data = rest.empty() ? std::string() : rest[0];
      if (counts.empty()) counts.assign(fields.size(), 1);
      if (fields.empty() || sizes.size() != fields.size() || types.size() != fields.size() ||
          counts.size() != fields.size()) {
        return Status::Error(file +
                             ": FIELDS, SIZE, TYPE and COUNT must list the same number of "
                             "columns");
      }
      const std::size_t n = have_points ? points : width * height;
      std::size_t stride = 0, columns = 0;
      int column_of[3] = {-1, -1, -1};
      for (std::size_t k = 0; k < fields.size(); ++k) {
        Field& f = fields[k];
        f.size = sizes[k];
        f.type = types[k];
        f.count = counts[k];
        if ((f.type != 'F' && f.type != 'I' && f.type != 'U') || !validSize(f.type, f.size) ||
            f.count == 0) {
          return Status::Error(file + ": field '" + f.name +
                               "' has an unsupported TYPE/SIZE/COUNT");
        }
        f.offset = stride;
        for (int a = 0; a < 3; ++a) {
          if (f.name == std::string(1, static_cast<char>('x' + a))) {
            column_of[a] = static_cast<int>(columns);
          }
        }
        stride += f.size * f.count;
        columns += f.count;
      }
      int idx[3];
      if (Status s = xyzIndex(fields, file, idx); !s) return s;
      if (data == "ascii") return readAscii(text, pos, n, columns, column_of, file);
      if (data == "binary") {
        const std::size_t have = text.size() - pos;
        if (stride == 0 || n > have / stride) return tooShort(file, n, stride, have);
        // PCD binary is the writing host's order; every PCD writer in use is little-endian.
        return readBinary(text.data() + pos, n, stride, fields, idx, !hostLittleEndian());
      }
      if (data == "binary_compressed") {
        return Status::Error(file +
                             ": binary_compressed PCD is not read by the report (convert "
                             "it with pcl_convert_pcd_ascii_binary, or write the map with "
                             "the pointcloud_map output)");
      }
      return Status::Error(file + ": unknown DATA '" + data + "' (expected ascii or binary)");
    }
  }
  return Status::Error(file + ": not a PCD file (no DATA line)");
}

Result<Points> readPly(const std::string& text, const std::string& file) {
  std::size_t pos = 0;
  std::string format;
  bool in_vertex = false, vertex_seen = false, before_vertex = false;
  std::size_t n = 0;
  std::vector<Field> fields;
  while (pos < text.size()) {
    const std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) break;
    std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "format") {
      words >> format;
    } else if (key == "element") {
      std::string name, count;
      words >> name >> count;
      in_vertex = name == "vertex";
      if (in_vertex) {
        if (!parseCount(count, n)) return Status::Error(file + ": malformed '" + line + "'");
        vertex_seen = true;
      } else if (!vertex_seen) {
        before_vertex = true;
      }
    } else if (key == "property" && in_vertex) {
      std::string type, name;
      words >> type >> name;
      if (type == "list") {
        return Status::Error(file + ": a list property in the vertex element is not supported");
      }
      Field f{name};
      if (type == "float" || type == "float32") {
        f.type = 'F', f.size = 4;
      } else if (type == "double" || type == "float64") {
        f.type = 'F', f.size = 8;
      } else if (type == "char" || type == "int8") {
        f.type = 'I', f.size = 1;
      } else if (type == "uchar" || type == "uint8") {
        f.type = 'U', f.size = 1;
      } else if (type == "short" || type == "int16") {
        f.type = 'I', f.size = 2;
      } else if (type == "ushort" || type == "uint16") {
        f.type = 'U', f.size = 2;
      } else if (type == "int" || type == "int32") {
        f.type = 'I', f.size = 4;
      } else if (type == "uint" || type == "uint32") {
        f.type = 'U', f.size = 4;
      } else {
        return Status::Error(file + ": unknown PLY property type '" + type + "'");
      }
      f.offset = fields.empty() ? 0 : fields.back().offset + fields.back().size;
      fields.push_back(f);
    } else if (key == "end_header") {
      if (!vertex_seen) return Status::Error(file + ": no vertex element");
      if (before_vertex) {
        return Status::Error(file + ": elements before 'vertex' are not supported");
      }
      int idx[3];
      if (Status s = xyzIndex(fields, file, idx); !s) return s;
      if (format == "ascii") {
        int column_of[3] = {idx[0], idx[1], idx[2]};
        return readAscii(text, pos, n, fields.size(), column_of, file);
      }
      if (format != "binary_little_endian" && format != "binary_big_endian") {
        return Status::Error(file + ": unknown PLY format '" + format + "'");
      }
      const std::size_t stride = fields.back().offset + fields.back().size;
      const std::size_t have = text.size() - pos;
      if (n > have / stride) return tooShort(file, n, stride, have);
      const bool swap = (format == "binary_little_endian") != hostLittleEndian();
      return readBinary(text.data() + pos, n, stride, fields, idx, swap);
    }
  }
  return Status::Error(file + ": not a PLY file (no end_header line)");
}

}  // namespace

core::Result<std::vector<Eigen::Vector3d>> readMapCloud(const std::filesystem::path& path) {
  auto bytes = io::readWholeFile(path);
  if (!bytes.ok()) return bytes.status();
  const std::string file = path.string();
  const std::string& text = *bytes;
  if (text.rfind("ply", 0) == 0) return readPly(text, file);
  if (path.extension() == ".pcd") return readPcd(text, file);
  return Status::Error(file + ": neither a PCD file nor a PLY file (no 'ply' magic line)");
}

}  // namespace omnimapper::report::detail
