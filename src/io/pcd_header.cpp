#include "omnimapper/io/pcd_header.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace omnimapper::io {

core::Status checkPcdPointCount(const std::filesystem::path& path) {
  std::error_code ec;
  const std::uintmax_t file_bytes = std::filesystem::file_size(path, ec);
  if (ec) return core::Status::Ok();  // the reader reports a missing file itself
  std::ifstream in(path, std::ios::binary);
  std::string line;
  double points = -1.0, width = -1.0, height = 1.0;
  std::vector<double> sizes, counts;
  std::string data;
  // A PCD header is a dozen short lines; stop early on anything else.
  for (int n = 0; n < 64 && std::getline(in, line); ++n) {
    std::istringstream fields(line);
    std::string key;
    fields >> key;
    if (key == "POINTS") fields >> points;
    if (key == "WIDTH") fields >> width;
    if (key == "HEIGHT") fields >> height;
    for (double v; (key == "SIZE" || key == "COUNT") && fields >> v;) {
      // PCL lays the fields out by SIZE before it checks it against TYPE:
      // an absurd SIZE makes it allocate (point count x SIZE) bytes in its
      // header reader, however small the file.
      if (key == "SIZE" && v != 1.0 && v != 2.0 && v != 4.0 && v != 8.0) {
        char buf[160];
        std::snprintf(buf, sizeof(buf), ": line %d: SIZE %.6g is not 1, 2, 4 or 8 bytes", n + 1,
                      v);
        return core::Status::Error(path.filename().string() + buf);
      }
      (key == "SIZE" ? sizes : counts).push_back(v);
    }
    if (key == "DATA") {
      fields >> data;
      break;
    }
  }
  // Without a DATA line PCL's header reader still sizes its buffer from
  // POINTS, so the count is checked with the most lenient bound (compressed).
  const bool no_data_line = data.empty();
  const double declared = points >= 0.0 ? points : width * height;
  if (!(declared >= 0.0)) return core::Status::Ok();
  double point_bytes = 0.0;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    point_bytes += sizes[k] * (k < counts.size() ? counts[k] : 1.0);
  }
  double need = declared * point_bytes;
  if (data == "ascii") {
    double values = 0.0;
    for (std::size_t k = 0; k < sizes.size(); ++k) values += k < counts.size() ? counts[k] : 1.0;
    need = declared * 2.0 * values;
  } else if (data == "binary_compressed" || no_data_line) {
    need /= 100.0;
  }
  if (need <= static_cast<double>(file_bytes)) return core::Status::Ok();
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                ": the header declares %.0f points (%s, at least %.0f bytes), but the file "
                "has only %ju bytes; a corrupt header or a truncated file",
                declared, no_data_line ? "no DATA line" : (data + " data").c_str(), need, file_bytes);
  return core::Status::Error(path.filename().string() + buf);
}

}  // namespace omnimapper::io
