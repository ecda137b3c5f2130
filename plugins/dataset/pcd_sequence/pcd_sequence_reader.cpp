#include "omnimapper/plugins/pcd_sequence_reader.h"

#include <fcntl.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>
#include <regex>

#include "dataset_folder.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/io/pcd_header.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "reader_params.h"

namespace omnimapper::plugins {

namespace fs = std::filesystem;

namespace {

// PCL 1.13 says why it cannot read a file only on stderr (pcl::console has no
// callback), so the reason is captured by pointing fd 2 at a temporary file
// for the duration of one PCL call. The mutex serialises captures; whatever
// else reached stderr meanwhile is written back afterwards when PCL
// succeeded, so nothing is lost, only delayed by one file read.
class StderrCapture {
 public:
  StderrCapture() : lock_(mutex()) {
    std::fflush(stderr);
    tmp_ = std::tmpfile();
    if (tmp_ == nullptr) return;
    saved_ = ::dup(STDERR_FILENO);
    if (saved_ < 0 || ::dup2(::fileno(tmp_), STDERR_FILENO) < 0) {
      if (saved_ >= 0) ::close(saved_);
      saved_ = -1;
      std::fclose(tmp_);
      tmp_ = nullptr;
    }
  }
  ~StderrCapture() { finish(); }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;

  /// Restores stderr and returns what was written to it.
  std::string finish() {
    std::string text;
    if (tmp_ == nullptr) return text;
    std::fflush(stderr);
    ::dup2(saved_, STDERR_FILENO);
    ::close(saved_);
    std::rewind(tmp_);
    char buffer[4096];
    std::size_t n;
    while ((n = std::fread(buffer, 1, sizeof(buffer), tmp_)) > 0) text.append(buffer, n);
    std::fclose(tmp_);
    tmp_ = nullptr;
    return text;
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  std::FILE* tmp_ = nullptr;
  int saved_ = -1;
};

// PCL's console output without its terminal colour codes, on one line.
std::string cleanReason(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\033') {
      while (i < text.size() && text[i] != 'm') ++i;
      continue;
    }
    out += text[i] == '\n' ? ' ' : text[i];
  }
  const auto b = out.find_first_not_of(' ');
  if (b == std::string::npos) return {};
  return out.substr(b, out.find_last_not_of(' ') - b + 1);
}

void forward(const std::string& captured) {
  if (!captured.empty()) std::fwrite(captured.data(), 1, captured.size(), stderr);
}

const pcl::PCLPointField* findField(const pcl::PCLPointCloud2& cloud, const std::string& name) {
  for (const auto& f : cloud.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::string fieldNames(const pcl::PCLPointCloud2& cloud) {
  std::string names;
  for (const auto& f : cloud.fields) names += (names.empty() ? "" : " ") + f.name;
  return names.empty() ? "none" : names;
}

// The T stored at p (unaligned, host byte order: PCD binary data is little-endian
// as written by PCL on the machines it runs on).
template <typename T>
double loadAs(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return static_cast<double>(v);
}

// Bytes of one value of a PCD numeric type; 0 for a type we do not decode.
std::size_t datatypeSize(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

// One value of a field of any PCD numeric type.
double fieldValue(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
      return loadAs<std::int8_t>(p);
    case pcl::PCLPointField::UINT8:
      return loadAs<std::uint8_t>(p);
    case pcl::PCLPointField::INT16:
      return loadAs<std::int16_t>(p);
    case pcl::PCLPointField::UINT16:
      return loadAs<std::uint16_t>(p);
    case pcl::PCLPointField::INT32:
      return loadAs<std::int32_t>(p);
    case pcl::PCLPointField::UINT32:
      return loadAs<std::uint32_t>(p);
    case pcl::PCLPointField::FLOAT32:
      return loadAs<float>(p);
    case pcl::PCLPointField::FLOAT64:
      return loadAs<double>(p);
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

bool hasXyz(const pcl::PCLPointCloud2& cloud) {
  return findField(cloud, "x") && findField(cloud, "y") && findField(cloud, "z");
}

// Header only: fields and size, no point data.
Status checkHeader(const fs::path& path) {
  // PCL's header reader already sizes the point buffer (see readPcdFile).
  if (Status s = io::checkPcdPointCount(path); !s)
    return Status::Error("pcd_sequence: " + s.message());
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 header;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_idx = 0;
  int rc = -1;
  std::string captured;
  {
    StderrCapture capture;
    try {
      rc = reader.readHeader(path.string(), header, origin, orientation, version, data_type,
                             data_idx);
    } catch (const std::exception& e) {
      rc = -1;
      std::fprintf(stderr, "%s\n", e.what());
    }
    captured = capture.finish();
  }
  const std::string reason = cleanReason(captured);
  if (rc < 0) {
    return Status::Error("pcd_sequence: " + path.filename().string() +
                         ": cannot read the PCD header" +
                         (reason.empty() ? std::string() : ": " + reason));
  }
  // PCL accepts any text as a header without fields (it only warns), so a
  // file that is not a PCD at all is recognised here.
  if (header.fields.empty()) {
    return Status::Error("pcd_sequence: " + path.filename().string() +
                         ": cannot read the PCD header: no FIELDS line (not a PCD file?)" +
                         (reason.empty() ? std::string() : "; PCL: " + reason));
  }
  forward(captured);
  if (!hasXyz(header)) {
    return Status::Error("pcd_sequence: " + path.filename().string() +
                         ": the cloud has no x, y, z fields (fields: " + fieldNames(header) + ")");
  }
  return Status::Ok();
}

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant,
// "chrono-compatible low-level date algorithms", days_from_civil).
std::int64_t daysFromCivil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

// The spellings of the reader's enum parameters, for reading them and for the stats.
constexpr core::EnumName<PcdSequenceOptions::StampSource> kStampSourceNames[] = {
    {PcdSequenceOptions::StampSource::kAuto, "auto"},
    {PcdSequenceOptions::StampSource::kPoses, "poses"},
    {PcdSequenceOptions::StampSource::kNames, "names"},
    {PcdSequenceOptions::StampSource::kRate, "rate"}};
constexpr core::EnumName<PcdSequenceOptions::PoseMatch> kPoseMatchNames[] = {
    {PcdSequenceOptions::PoseMatch::kOrder, "order"},
    {PcdSequenceOptions::PoseMatch::kStamp, "stamp"}};

}  // namespace

std::optional<Timestamp> stampFromPcdName(const std::string& stem) {
  // PCL's grabbers (pcl_openni_grabber, PCDGrabber tests) write
  // frame_YYYYMMDDTHHMMSS.ffffff, boost's ISO "undelimited" local time; we
  // read it as UTC, the only zone the name can be read in without a guess.
  static const std::regex grabber(
      R"(^(?:.*_)?(\d{4})(\d{2})(\d{2})T(\d{2})(\d{2})(\d{2})(?:\.(\d{1,9}))?$)");
  static const std::regex number(R"(^(?:[A-Za-z][A-Za-z0-9]*_)?(\d+(?:\.\d+)?)$)");
  std::smatch m;
  if (std::regex_match(stem, m, grabber)) {
    auto num = [&](int i) { return std::strtol(m[i].str().c_str(), nullptr, 10); };
    const long year = num(1), month = num(2), day = num(3), hour = num(4), minute = num(5),
               second = num(6);
    if (month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 || minute > 59 || second > 60) {
      return std::nullopt;
    }
    std::string frac = m[7].matched ? m[7].str() : "";
    frac.resize(9, '0');
    const std::int64_t days =
        daysFromCivil(year, static_cast<unsigned>(month), static_cast<unsigned>(day));
    const std::int64_t s = days * 86400 + hour * 3600 + minute * 60 + second;
    return Timestamp(s * 1000000000LL + std::strtoll(frac.c_str(), nullptr, 10));
  }
  if (std::regex_match(stem, m, number)) {
    const std::string text = m[1].str();
    if (text.size() == 19 && text.find('.') == std::string::npos) {
      errno = 0;
      const long long ns = std::strtoll(text.c_str(), nullptr, 10);
      if (errno == ERANGE) return std::nullopt;
      return Timestamp(ns);
    }
    auto t = io::parseSecondsExact(text);
    if (t.ok()) return *t;
  }
  return std::nullopt;
}

Status PcdSequenceOptions::validate() const {
  if (folder.empty()) return Status::Error("pcd_sequence: no dataset folder given (path)");
  if (sensor.empty()) return Status::Error("pcd_sequence: sensor must not be empty");
  if (!poses.empty() && (pose_sensor.empty() || pose_sensor == sensor)) {
    return Status::Error("pcd_sequence: pose_sensor must be non-empty and differ from sensor '" +
                         sensor + "'");
  }
  if (!(rate >= 0.0) || !std::isfinite(rate)) {
    return Status::Error("pcd_sequence: rate must be >= 0 Hz, got " + std::to_string(rate));
  }
  if (!(max_pose_gap > 0.0)) {
    return Status::Error("pcd_sequence: max_pose_gap must be > 0 s, got " +
                         std::to_string(max_pose_gap));
  }
  if (stamp_source == StampSource::kRate && !(rate > 0.0)) {
    return Status::Error("pcd_sequence: stamp_source rate needs rate > 0 (Hz)");
  }
  if (stamp_source == StampSource::kPoses && (poses.empty() || pose_match != PoseMatch::kOrder)) {
    return Status::Error(
        "pcd_sequence: stamp_source poses needs a poses log with pose_match order");
  }
  return Status::Ok();
}

Result<std::unique_ptr<PcdSequenceReader>> PcdSequenceReader::open(
    const PcdSequenceOptions& options) {
  if (Status s = options.validate(); !s) return s;
  std::error_code ec;
  const fs::path& folder = options.folder;
  if (Status s = detail::checkDatasetFolder("pcd_sequence", "dataset", folder); !s) return s;
  std::unique_ptr<PcdSequenceReader> reader(new PcdSequenceReader());
  reader->options_ = options;
  std::vector<File>& files = reader->files_;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.path().extension() == ".pcd" && entry.is_regular_file(ec)) {
      files.push_back({entry.path(), Timestamp()});
    }
  }
  if (ec) {
    return Status::Error("pcd_sequence: cannot list '" + folder.string() + "': " + ec.message());
  }
  if (files.empty()) {
    return Status::Error("pcd_sequence: no .pcd files in '" + folder.string() + "'");
  }
  std::sort(files.begin(), files.end(), [](const File& a, const File& b) {
    return a.path.filename().string() < b.path.filename().string();
  });
  for (const File& f : files) {
    if (Status s = checkHeader(f.path); !s) return s;
  }

  if (Status s = reader->readPoseLog(); !s) return s;
  if (Status s = reader->settleStamps(); !s) return s;
  io::OrderCounts counts;
  auto where = [](const File& f) { return f.path.filename().string() + ": "; };
  auto ref = [](const File& f) { return "of " + f.path.filename().string(); };
  if (Status s =
          io::applyOrderPolicy(files, options.error_policy, "pcd_sequence: ", where, ref, &counts);
      !s) {
    return s;
  }
  reader->stats_.add(counts);
  if (counts.dropped_unsorted + counts.dropped_duplicates > 0) {
    detail::logger("plugin.pcd_sequence")
        ->warn("pcd_sequence: dropped {} unsorted and {} duplicate files (first: {})",
               counts.dropped_unsorted, counts.dropped_duplicates, counts.first_problem);
  }
  if (options.pose_match == PcdSequenceOptions::PoseMatch::kStamp && !reader->poses_.empty()) {
    const std::int64_t gap = std::llround(options.max_pose_gap * 1e9);
    for (const File& f : files) {
      if (!reader->poses_.nearest(f.stamp, gap)) ++reader->stats_.files_without_pose;
    }
  }
  reader->stats_.files = files.size();
  reader->stats_.poses = reader->poses_.size();

  // Merge: by stamp, clouds first at equal stamps.
  std::vector<std::vector<Timestamp>> stamps(2);
  for (const File& f : files) stamps[0].push_back(f.stamp);
  for (std::size_t i = 0; i < reader->poses_.size(); ++i)
    stamps[1].push_back(reader->poses_.stamp(i));
  reader->setStreamIndex(core::StreamIndex::merge({options.sensor, options.pose_sensor}, stamps));
  return reader;
}

// The file stamps: from the pose log (order mode), the file names or the rate, as
// stamp_source says (auto: in that order of preference).
Status PcdSequenceReader::settleStamps() {
  using Source = PcdSequenceOptions::StampSource;
  const PcdSequenceOptions& options = options_;
  Source source = options.stamp_source;
  const File* unnamed = nullptr;  // the first file whose name holds no stamp
  std::vector<std::optional<Timestamp>> from_names(files_.size());
  for (std::size_t i = 0; i < files_.size(); ++i) {
    from_names[i] = stampFromPcdName(files_[i].path.stem().string());
    if (!from_names[i] && unnamed == nullptr) unnamed = &files_[i];
  }
  if (source == Source::kAuto) {
    if (!poses_.empty() && options.pose_match == PcdSequenceOptions::PoseMatch::kOrder) {
      source = Source::kPoses;
    } else if (unnamed == nullptr) {
      source = Source::kNames;
    } else if (options.rate > 0.0) {
      source = Source::kRate;
    }
  }
  if (source == Source::kAuto || (source == Source::kNames && unnamed != nullptr)) {
    return Status::Error(
        "pcd_sequence: " + unnamed->path.filename().string() +
        ": no timestamp in the file name (expected seconds like 1234.567, 19-digit "
        "nanoseconds, or frame_YYYYMMDDTHHMMSS.ffffff); give rate (Hz) or a poses log");
  }
  for (std::size_t i = 0; i < files_.size(); ++i) {
    switch (source) {
      case Source::kPoses:
        files_[i].stamp = poses_.stamp(i);
        break;
      case Source::kNames:
        files_[i].stamp = *from_names[i];
        break;
      default:  // kRate: exact for integer periods in ns, rounded otherwise
        files_[i].stamp = Timestamp(std::llround(static_cast<double>(i) * 1e9 / options.rate));
        break;
    }
  }
  stats_.stamp_source = core::enumName(kStampSourceNames, source);
  return Status::Ok();
}

// The pose log. In order mode its lines are the files' stamps, so it must
// already be strictly increasing (no policy may drop or move a line).
Status PcdSequenceReader::readPoseLog() {
  const PcdSequenceOptions& options = options_;
  const fs::path& folder = options.folder;
  std::error_code ec;
  if (options.poses.empty()) return Status::Ok();
  pose_path_ = options.poses.is_absolute() ? options.poses : folder / options.poses;
  if (!fs::is_regular_file(pose_path_, ec)) {
    return Status::Error("pcd_sequence: pose log '" + pose_path_.string() + "' does not exist");
  }
  io::TrajectoryReadOptions ro;
  ro.format = io::TrajectoryFormat::kTum;
  ro.order_policy = options.pose_match == PcdSequenceOptions::PoseMatch::kOrder
                        ? io::OrderPolicy::kFail
                        : options.error_policy;
  auto poses = io::readTrajectory(pose_path_, ro);
  if (!poses.ok()) return Status::Error("pcd_sequence: " + poses.error());
  poses_ = std::move(poses).value();
  if (options.pose_match == PcdSequenceOptions::PoseMatch::kOrder &&
      poses_.size() != files_.size()) {
    return Status::Error("pcd_sequence: " + pose_path_.filename().string() + " has " +
                         std::to_string(poses_.size()) + " poses but '" + folder.string() +
                         "' has " + std::to_string(files_.size()) +
                         " .pcd files; pose_match order needs one line per file, in file-name "
                         "order (or use pose_match: stamp)");
  }
  pose_columns_ = std::make_shared<const std::vector<std::string>>(
      std::vector<std::string>{"x", "y", "z", "qx", "qy", "qz", "qw"});
  return Status::Ok();
}

std::vector<std::string> PcdSequenceReader::sensors() const {
  if (pose_columns_) return {options_.sensor, options_.pose_sensor};
  return {options_.sensor};
}

std::vector<fs::path> PcdSequenceReader::files() const {
  std::vector<fs::path> out;
  for (const File& f : files_) out.push_back(f.path);
  return out;
}

core::Element PcdSequenceReader::indexedElement(const core::StreamIndex::Entry& entry) const {
  core::Element e;
  e.location.index = entry.record;
  e.location.path = entry.sensor == 0 ? files_[entry.record].path.string() : pose_path_.string();
  return e;
}

Result<std::shared_ptr<const core::RawData>> PcdSequenceReader::loadRaw(
    const core::Element& element) {
  const std::uint64_t i = element.location.index;
  if (element.sensor == options_.sensor && i < files_.size() && files_[i].stamp == element.stamp) {
    auto cloud = readPcdFile(files_[i].path);
    if (!cloud.ok()) return cloud.status();
    return std::shared_ptr<const core::RawData>(std::move(cloud).value());
  }
  if (pose_columns_ && element.sensor == options_.pose_sensor && i < poses_.size() &&
      poses_.stamp(i) == element.stamp) {
    std::vector<double> v(7);
    poses_.pose(i).toArray(v.data());  // (x, y, z, qx, qy, qz, qw), the columns' order
    return std::shared_ptr<const core::RawData>(
        std::make_shared<io::NumericRecord>(pose_columns_, std::move(v)));
  }
  return Status::Error("pcd_sequence: element " + std::to_string(element.id) + " (" +
                       element.sensor + " at " + element.stamp.toString() +
                       " s) is not one of this reader's");
}

Result<std::shared_ptr<const core::PointCloud>> readPcdFile(const fs::path& path) {
  // PCL sizes its buffer from the header before reading: a corrupt point
  // count would be a std::bad_alloc, not an error naming the file.
  if (Status s = io::checkPcdPointCount(path); !s)
    return Status::Error("pcd_sequence: " + s.message());
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  int rc = -1;
  std::string captured;
  {
    StderrCapture capture;
    try {
      rc = reader.read(path.string(), blob, origin, orientation, version);
    } catch (const std::exception& e) {
      rc = -1;
      std::fprintf(stderr, "%s\n", e.what());
    }
    captured = capture.finish();
  }
  const std::string name = path.filename().string();
  if (rc < 0) {
    const std::string reason = cleanReason(captured);
    return Status::Error("pcd_sequence: " + name + ": cannot read the PCD file" +
                         (reason.empty() ? std::string() : ": " + reason));
  }
  forward(captured);
  const pcl::PCLPointField* fx = findField(blob, "x");
  const pcl::PCLPointField* fy = findField(blob, "y");
  const pcl::PCLPointField* fz = findField(blob, "z");
  if (!fx || !fy || !fz) {
    return Status::Error("pcd_sequence: " + name +
                         ": the cloud has no x, y, z fields (fields: " + fieldNames(blob) + ")");
  }
  const pcl::PCLPointField* fi = findField(blob, "intensity");
  const pcl::PCLPointField* fc = findField(blob, "rgb");
  if (!fc) fc = findField(blob, "rgba");
  if (fc && fc->datatype != pcl::PCLPointField::FLOAT32 &&
      fc->datatype != pcl::PCLPointField::UINT32 && fc->datatype != pcl::PCLPointField::INT32) {
    fc = nullptr;  // not a packed 32-bit colour; nothing we could decode
  }
  // PCL takes a header's SIZE and TYPE as they come: a header without TYPE
  // lines, or with a SIZE smaller than its TYPE's, gives fields whose values
  // run past the end of the point (and, for the last point, of the data).
  for (const pcl::PCLPointField* f : {fx, fy, fz, fi, fc}) {
    if (f && static_cast<std::size_t>(f->offset) + std::max<std::size_t>(datatypeSize(f->datatype), 1) >
                 blob.point_step) {
      return Status::Error("pcd_sequence: " + name + ": field '" + f->name + "' (" +
                           std::to_string(datatypeSize(f->datatype)) + " bytes at offset " +
                           std::to_string(f->offset) + ") does not fit the point's " +
                           std::to_string(blob.point_step) +
                           " bytes: the header's SIZE and TYPE lines disagree");
    }
  }
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (blob.data.size() < static_cast<std::size_t>(blob.row_step) * blob.height ||
      static_cast<std::size_t>(blob.point_step) * blob.width > blob.row_step) {
    return Status::Error("pcd_sequence: " + name +
                         ": the point data is shorter than the header's " + std::to_string(n) +
                         " points");
  }
  auto cloud = std::make_shared<core::PointCloud>();
  cloud->width = blob.width;
  cloud->height = blob.height;
  cloud->points.resize(n);
  if (fi) cloud->intensity.resize(n);
  if (fc) cloud->rgb.resize(n);
  std::size_t k = 0;
  for (std::uint32_t row = 0; row < blob.height; ++row) {
    for (std::uint32_t col = 0; col < blob.width; ++col, ++k) {
      const std::uint8_t* p = blob.data.data() + static_cast<std::size_t>(row) * blob.row_step +
                              static_cast<std::size_t>(col) * blob.point_step;
      cloud->points[k] =
          Eigen::Vector3f(static_cast<float>(fieldValue(p + fx->offset, fx->datatype)),
                          static_cast<float>(fieldValue(p + fy->offset, fy->datatype)),
                          static_cast<float>(fieldValue(p + fz->offset, fz->datatype)));
      if (fi) cloud->intensity[k] = static_cast<float>(fieldValue(p + fi->offset, fi->datatype));
      if (fc) {
        std::uint32_t packed;
        std::memcpy(&packed, p + fc->offset, 4);
        cloud->rgb[k] = packed & 0x00FFFFFFu;
      }
    }
  }
  return std::shared_ptr<const core::PointCloud>(std::move(cloud));
}

namespace {

// The reader's parameters (docs/plugins/pcd_sequence.md).
Result<PcdSequenceOptions> pcdSequenceOptionsFrom(const core::ParameterMap& p) {
  PcdSequenceOptions o;
  if (Status s = detail::readDatasetParams(
          p,
          {"sensor", "poses", "pose_sensor", "pose_match", "max_pose_gap", "stamp_source", "rate"},
          &o.folder, &o.error_policy);
      !s)
    return s;
  detail::ParamReader r(p);
  r.text("sensor", &o.sensor);
  r.text("poses", &o.poses);
  r.text("pose_sensor", &o.pose_sensor);
  r.choice("pose_match", kPoseMatchNames, &o.pose_match);
  r.real("max_pose_gap", &o.max_pose_gap, 0.0, 1e6, false);
  r.choice("stamp_source", kStampSourceNames, &o.stamp_source);
  r.real("rate", &o.rate, 0.0, 1e9, true);
  if (!r.ok()) return r.status();
  return o;
}

}  // namespace

Status registerPcdSequenceReader(core::PluginRegistry& registry) {
  return registry.registerDatasetReader(
      "pcd_sequence", detail::readerFactory(&pcdSequenceOptionsFrom, &PcdSequenceReader::open));
}

}  // namespace omnimapper::plugins
