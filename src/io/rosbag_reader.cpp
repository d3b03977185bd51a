// ROS 1 bag input: sensor_msgs/LaserScan scans with nav_msgs/Odometry or /tf odometry, read with
// Debian's rosbag_storage (bz2 and lz4 chunks are its own business).
#include "io/rosbag_reader.h"

#include <bzlib.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <roslz4/lz4s.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "landscape/core/error.h"

namespace landscape {
namespace {

constexpr const char* kLaserScanType = "sensor_msgs/LaserScan";
constexpr const char* kOdometryType = "nav_msgs/Odometry";
constexpr const char* kTfType = "tf2_msgs/TFMessage";
constexpr const char* kPointCloud2Type = "sensor_msgs/PointCloud2";
/// Points a PointCloud2 may carry (a 128-ring LiDAR gives about 260000 a turn).
constexpr std::size_t kMaxCloudPoints = 10000000;
/// Beams a LaserScan may carry (a 0.01 deg scanner over 360 deg has 36000).
constexpr std::size_t kMaxBeams = 100000;

double yawOf(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

Pose2D planarPose(const geometry_msgs::Transform& t) {
  return {t.translation.x, t.translation.y, yawOf(t.rotation)};
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

/// Bytes of a record header that rosbag_storage would be asked to buffer (real ones hold a few
/// fields of at most some hundred bytes).
constexpr std::uint64_t kMaxRecordHeader = 1 << 20;
/// Bytes a chunk may unpack to (rosbag records 768 KiB chunks unless told otherwise).
constexpr std::uint32_t kMaxChunk = 1u << 30;
/// The magic line that opens a rosbag 2.0 file.
constexpr std::string_view kBagMagic = "#ROSBAG V2.0\n";

/// Little-endian uint32 at `p`.
std::uint32_t readU32(const char* p) {
  const auto* b = reinterpret_cast<const unsigned char*>(p);
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
}

/// \brief Walks a message's serialized bytes (ROS 1 serialization: little-endian, each string and
/// variable-length array prefixed by its uint32 length) and checks that every length fits in
/// the bytes that follow. rosbag's deserializer resizes a vector to its length field before it
/// checks the data (a LaserScan claiming 1.3e9 ranges asked for 5.2 GB; found by fuzzing).
class SerializedLayout {
 public:
  SerializedLayout(const std::uint8_t* data, std::size_t size) : data_(data), left_(size) {}
  void skip(std::uint64_t bytes) {
    if (bytes > left_)
      throw ros::serialization::StreamOverrunException("a message's field runs past its " +
                                                       std::to_string(left_) + " remaining bytes");
    data_ += bytes;
    left_ -= bytes;
  }
  std::uint32_t count() {
    const std::uint8_t* at = data_;
    skip(4);
    return readU32(reinterpret_cast<const char*>(at));
  }
  /// A string or an array of `element` bytes per element.
  void array(std::uint64_t element) { skip(element * count()); }
  void header() {
    skip(12);  // seq, stamp
    array(1);  // frame_id
  }

 private:
  const std::uint8_t* data_;
  std::size_t left_;
};

void checkLayout(SerializedLayout& l, const sensor_msgs::LaserScan*) {
  l.header();
  l.skip(7 * 4);  // angle_min ... range_max
  l.array(4);     // ranges
  l.array(4);     // intensities
}
void checkLayout(SerializedLayout& l, const nav_msgs::Odometry*) {
  l.header();
  l.array(1);            // child_frame_id
  l.skip((7 + 36) * 8);  // pose with covariance
  l.skip((6 + 36) * 8);  // twist with covariance
}
void checkLayout(SerializedLayout& l, const tf2_msgs::TFMessage*) {
  for (std::uint32_t n = l.count(), i = 0; i < n; ++i) {
    l.header();
    l.array(1);     // child_frame_id
    l.skip(7 * 8);  // translation, rotation
  }
}
void checkLayout(SerializedLayout& l, const sensor_msgs::PointCloud2*) {
  l.header();
  l.skip(8);  // height, width
  for (std::uint32_t n = l.count(), i = 0; i < n; ++i) {
    l.array(1);  // name
    l.skip(9);   // offset, datatype, count
  }
  l.skip(9);   // is_bigendian, point_step, row_step
  l.array(1);  // data
  l.skip(1);   // is_dense
}

/// m.instantiate<M>() once the message's lengths are known to fit its bytes (SerializedLayout);
/// null when the message is not an M. \throws ros::serialization::StreamOverrunException.
template <class M>
boost::shared_ptr<M> instantiateChecked(const rosbag::MessageInstance& m) {
  if (!m.isType<M>()) return nullptr;
  std::vector<std::uint8_t> bytes(m.size());
  ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(out);
  SerializedLayout layout(bytes.data(), bytes.size());
  checkLayout(layout, static_cast<const M*>(nullptr));
  auto msg = boost::make_shared<M>();
  ros::serialization::IStream in(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::deserialize(in, *msg);
  return msg;
}

/// \brief Checks one record header (a run of fields, each a uint32 length then "name=value") and
/// returns its fields. rosbag_storage's ros::Header::parse trusts each field's length up to 1e6
/// bytes, past the end of its buffer (a fuzzed bag read out of bounds, tests/fuzz).
/// \throws InputError naming the byte offset.
std::vector<std::pair<std::string, std::string>> checkRecordHeader(const std::string& path,
                                                                   std::uint64_t offset,
                                                                   const std::string& header) {
  std::vector<std::pair<std::string, std::string>> fields;
  std::size_t at = 0;
  while (at < header.size()) {
    if (header.size() - at < 4)
      throw InputError(path, 0,
                       "bag record at byte " + std::to_string(offset) + ": a header field is cut off");
    const std::uint32_t length = readU32(header.data() + at);
    at += 4;
    if (length > header.size() - at)
      throw InputError(path, 0,
                       "bag record at byte " + std::to_string(offset) + ": a header field of " +
                           std::to_string(length) + " bytes runs past its header");
    const std::string field = header.substr(at, length);
    at += length;
    const std::size_t eq = field.find('=');
    if (eq == std::string::npos)
      throw InputError(path, 0,
                       "bag record at byte " + std::to_string(offset) + ": a header field has no '='");
    fields.emplace_back(field.substr(0, eq), field.substr(eq + 1));
  }
  return fields;
}

/// \brief Walks the records of `in` from `begin` to `end` (rosbag 2.0: header length, header,
/// data length, data), checking every length against what is left and every header's fields,
/// before rosbag_storage parses them; the records of an uncompressed chunk are walked too.
/// \throws InputError naming the byte offset of the bad record.
/// Where the top-level records start, and where the records that point into the file point to:
/// the bag header's index_pos (op 0x03) and each chunk info's chunk_pos (op 0x06), which
/// rosbag_storage seeks to and reads as records.
struct BagLayout {
  std::set<std::uint64_t> starts;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> pointers;  ///< (record, position it names)
};

/// Little-endian uint64 of a header field's value, or none when it is not 8 bytes.
std::optional<std::uint64_t> fieldU64(const std::string& value) {
  if (value.size() != 8) return std::nullopt;
  return static_cast<std::uint64_t>(readU32(value.data())) |
         static_cast<std::uint64_t>(readU32(value.data() + 4)) << 32;
}

/// The uncompressed bytes of a chunk's `data` (bz2 or lz4, as rosbag_storage writes them), which
/// must come to `size` bytes. \throws InputError.
std::string decompressChunk(const std::string& path, std::uint64_t record, const std::string& compression,
                            std::string data, std::uint32_t size) {
  std::string out(size, '\0');
  unsigned int length = size;
  int rc = -1;
  if (compression == "bz2")
    rc = BZ2_bzBuffToBuffDecompress(out.data(), &length, data.data(), static_cast<unsigned int>(data.size()),
                                    0, 0) == BZ_OK
             ? 0
             : -1;
  else if (compression == "lz4")
    rc = roslz4_buffToBuffDecompress(data.data(), static_cast<unsigned int>(data.size()), out.data(),
                                     &length) == ROSLZ4_OK
             ? 0
             : -1;
  else
    throw InputError(path, 0,
                     "bag record at byte " + std::to_string(record) + ": a chunk compressed as '" +
                         compression + "' (none, bz2 and lz4 are read)");
  if (rc != 0 || length != size)
    throw InputError(path, 0,
                     "bag record at byte " + std::to_string(record) + ": a " + compression +
                         " chunk that does not decompress to the " + std::to_string(size) +
                         " bytes it names");
  return out;
}

/// `starts`: where the walked records start, relative to `begin` (a chunk's records, which its
/// index records point to).
void checkBagRecords(const std::string& path, std::istream& in, std::uint64_t begin, std::uint64_t end,
                     BagLayout* layout = nullptr, std::set<std::uint64_t>* starts = nullptr) {
  std::set<std::uint64_t> chunk_records;  // the last chunk's, relative to its data
  bool chunk_seen = false;
  std::uint64_t at = begin;
  char word[4];
  std::string header;
  while (at < end) {
    const auto need = [&](std::uint64_t bytes, const char* what) {
      if (end - at < bytes)
        throw InputError(path, 0, "bag record at byte " + std::to_string(at) + ": " + what + " is cut off");
    };
    const std::uint64_t record = at;
    if (layout) layout->starts.insert(record);
    if (starts) starts->insert(record - begin);
    need(4, "the header length");
    in.seekg(static_cast<std::streamoff>(at));
    in.read(word, 4);
    at += 4;
    const std::uint64_t header_length = readU32(word);
    if (header_length > kMaxRecordHeader)
      throw InputError(path, 0,
                       "bag record at byte " + std::to_string(record) + ": a header of " +
                           std::to_string(header_length) + " bytes");
    need(header_length, "the header");
    header.resize(header_length);
    in.read(header.data(), static_cast<std::streamsize>(header_length));
    at += header_length;
    const auto fields = checkRecordHeader(path, record, header);
    need(4, "the data length");
    in.read(word, 4);
    at += 4;
    const std::uint64_t data_length = readU32(word);
    need(data_length, "the data");
    if (!in) throw InputError(path, 0, "bag record at byte " + std::to_string(record) + ": cannot be read");
    const auto field = [&](const char* name) {
      for (const auto& [key, value] : fields)
        if (key == name) return value;
      return std::string();
    };
    const auto readData = [&] {  // the record's data, which the walk has bounded by `end`
      std::string data(data_length, '\0');
      in.seekg(static_cast<std::streamoff>(at));
      in.read(data.data(), static_cast<std::streamsize>(data_length));
      if (!in) throw InputError(path, 0, "bag record at byte " + std::to_string(record) + ": cannot be read");
      return data;
    };
    // the bag header and the chunk infos name positions rosbag seeks to and reads a record at
    // (tests/fuzz: an index_pos into the middle of a record, read as a 2.3 GB header length)
    const std::string op = field("op");
    if (layout && (op == std::string(1, '\x03') || op == std::string(1, '\x06'))) {
      const auto position = fieldU64(field(op == std::string(1, '\x03') ? "index_pos" : "chunk_pos"));
      if (!position)
        throw InputError(
            path, 0, "bag record at byte " + std::to_string(record) + ": no 8-byte index_pos or chunk_pos");
      layout->pointers.emplace_back(record, *position);
    }
    // a chunk (op 0x05) stored uncompressed holds records rosbag parses the same way; a compressed
    // one gets the buffer its size field asks for (tests/fuzz: 4 GiB), so that is bounded
    if (field("op") == std::string(1, '\x05')) {
      const std::string size = field("size");
      if (size.size() != 4 || readU32(size.data()) > kMaxChunk)
        throw InputError(path, 0,
                         "bag record at byte " + std::to_string(record) +
                             ": a chunk whose size field is not " + "a size of at most " +
                             std::to_string(kMaxChunk >> 20) + " MiB");
      // and its records are walked, decompressed when they are: rosbag_storage reads a message at
      // the offset an index record gives, trusting the header length it finds there (tests/fuzz:
      // an offset into the middle of a record of an lz4 chunk, a SEGV)
      chunk_records.clear();
      chunk_seen = true;
      const std::string compression = field("compression");
      if (compression == "none") {
        checkBagRecords(path, in, at, at + data_length, nullptr, &chunk_records);
      } else {
        std::string data = readData();
        std::istringstream chunk(
            decompressChunk(path, record, compression, std::move(data), readU32(size.data())));
        checkBagRecords(path, chunk, 0, readU32(size.data()), nullptr, &chunk_records);
      }
    }
    // an index record (op 0x04) follows its chunk: count entries of time (8 bytes) and offset
    if (field("op") == std::string(1, '\x04')) {
      const std::string count = field("count");
      if (count.size() != 4 || static_cast<std::uint64_t>(readU32(count.data())) * 12 != data_length)
        throw InputError(
            path, 0,
            "bag record at byte " + std::to_string(record) + ": an index whose count is not its size");
      std::string data = readData();
      for (std::size_t e = 0; e + 12 <= data.size(); e += 12) {
        const std::uint32_t offset = readU32(data.data() + e + 8);
        if (!chunk_seen || chunk_records.count(offset) == 0)
          throw InputError(path, 0,
                           "bag record at byte " + std::to_string(record) + ": an index entry names byte " +
                               std::to_string(offset) + " of its chunk, where no record starts");
      }
    }
    // a connection's data (op 0x07) is a header too: topic, type, md5sum, message definition
    // (tests/fuzz: a field length in it read 15 KB past rosbag's buffer)
    if (field("op") == std::string(1, '\x07')) {
      if (data_length > kMaxRecordHeader)
        throw InputError(path, 0,
                         "bag record at byte " + std::to_string(record) + ": a connection header of " +
                             std::to_string(data_length) + " bytes");
      std::string data = readData();
      checkRecordHeader(path, record, data);
    }
    at += data_length;
  }
}

/// Checks the whole bag's record structure before rosbag_storage opens it. \throws InputError.
void checkBag(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  std::string magic(kBagMagic.size(), '\0');
  in.seekg(0);
  in.read(magic.data(), static_cast<std::streamsize>(magic.size()));
  if (!in || magic != kBagMagic) throw InputError(path, 1, "not a ROS 1 bag (no '#ROSBAG V2.0' line)");
  BagLayout layout;
  checkBagRecords(path, in, kBagMagic.size(), size, &layout);
  for (const auto& [record, position] : layout.pointers)
    if (position != size && layout.starts.count(position) == 0)
      throw InputError(path, 0,
                       "bag record at byte " + std::to_string(record) + " points to byte " +
                           std::to_string(position) + ", where no record starts");
}

/// rosbag::Bag makes a pluginlib loader for its encryption plugins whenever a Bag is made: it reads
/// the plugin XML and dlopens the plugin library, and dlcloses it when the Bag goes. That costs
/// 2.4 ms and keeps about 16 KB for every Bag made, where opening a closed Bag again costs 0.3 ms
/// (a 4.7 KB bag, -O2; under ASan the load dominates a fuzz input). So closed bags are kept and
/// lent again: a Python loop over thousands of bags stays flat, and the bag fuzzer runs its inputs.
class BagPool {
 public:
  struct Return {
    void operator()(rosbag::Bag* bag) const { BagPool::instance().giveBack(bag); }
  };
  using Lease = std::unique_ptr<rosbag::Bag, Return>;

  static Lease lend() {
    BagPool& pool = instance();
    std::lock_guard<std::mutex> lock(pool.mutex_);
    if (pool.idle_.empty()) return Lease(new rosbag::Bag);
    Lease bag(pool.idle_.back().release());
    pool.idle_.pop_back();
    return bag;
  }

 private:
  /// Bags a pool keeps: one for each reader a program has open at once, up to this many.
  static constexpr std::size_t kMaxIdle = 8;

  /// Never destroyed: a Bag destroyed after class_loader's own statics at exit could crash.
  static BagPool& instance() {
    static BagPool* pool = new BagPool;
    return *pool;
  }

  /// A bag comes back closed and with the encryptor a new Bag has, so no state of the last file
  /// (an encrypted bag's plugin) reaches the next one.
  void giveBack(rosbag::Bag* bag) {
    std::unique_ptr<rosbag::Bag> owned(bag);
    try {
      owned->close();
      owned->setEncryptorPlugin("rosbag/NoEncryptor");
    } catch (const std::exception&) {
      return;  // not reusable: destroyed
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (idle_.size() < kMaxIdle) idle_.push_back(std::move(owned));
  }

  std::mutex mutex_;
  std::vector<std::unique_ptr<rosbag::Bag>> idle_;
};

/// The topics of each message type in an open bag.
std::map<std::string, std::vector<std::string>> topicsByType(rosbag::Bag& bag) {
  rosbag::View all(bag);
  std::map<std::string, std::vector<std::string>> by_type;
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    auto& list = by_type[c->datatype];
    if (std::find(list.begin(), list.end(), c->topic) == list.end()) list.push_back(c->topic);
  }
  return by_type;
}

/// The topic of `type` to read: `asked` (which must be among `found`), or the only one found.
std::string chooseTopic(const std::string& path, const std::vector<std::string>& found,
                        const std::string& asked, const char* type, const char* option) {
  if (!asked.empty()) {
    if (std::find(found.begin(), found.end(), asked) == found.end())
      throw InputError(path, 0,
                       "no " + std::string(type) + " topic '" + asked + "' (the bag's: " + join(found) + ")");
    return asked;
  }
  if (found.empty()) throw InputError(path, 0, "the bag has no " + std::string(type) + " topic");
  if (found.size() > 1)
    throw InputError(
        path, 0, "several " + std::string(type) + " topics (" + join(found) + "): choose one with " + option);
  return found.front();
}

class RosBagReader final : public LogReader {
 public:
  RosBagReader(const std::string& path, const BagTopics& topics) : path_(path) {
    warn_ = [](const std::string& message) { std::cerr << "landscape: warning: " << message << "\n"; };
    checkBag(path);
    try {
      bag_->open(path, rosbag::bagmode::Read);
      chooseTopics(topics);
      readOdometryAndMount();
      view_ = std::make_unique<rosbag::View>(*bag_, rosbag::TopicQuery(scan_topic_));
      it_ = view_->begin();
    } catch (const rosbag::BagException& e) {
      throw InputError(path_, 0, std::string("not a readable ROS 1 bag: ") + e.what());
    } catch (const ros::Exception& e) {
      throw InputError(path_, 0, std::string("a message cannot be read: ") + e.what());
    }
    params_["scan_topic"] = scan_topic_;
    params_["odom_topic"] = odom_topic_.empty() ? "/tf" : odom_topic_;
  }

  bool next(Scan& scan) override {
    try {
      while (it_ != view_->end()) {
        checkInterrupt();
        const rosbag::MessageInstance& m = *it_;  // valid until the iterator moves on
        ++message_;
        const auto msg = instantiateChecked<sensor_msgs::LaserScan>(m);
        const double received = m.getTime().toSec();
        ++it_;
        if (!msg) continue;
        fill(scan, *msg, received);
        return true;
      }
    } catch (const rosbag::BagException& e) {
      throw InputError(path_, message_, std::string("scan message cannot be read: ") + e.what());
    } catch (const ros::Exception& e) {
      throw InputError(path_, message_, std::string("scan message cannot be read: ") + e.what());
    }
    if (extrapolated_ > 0)
      warn_(path_ + ": " + std::to_string(extrapolated_) +
            " scans come before the first odometry pose; they take it");
    return false;
  }

  Format format() const override { return Format::RosBag; }
  const LogStats& stats() const override { return stats_; }
  const std::map<std::string, std::string>& params() const override { return params_; }
  void setWarningHandler(WarningHandler handler) override { warn_ = std::move(handler); }

 private:
  void fail(const std::string& problem) const {
    throw InputError(path_, message_, "message " + std::to_string(message_) + ": " + problem);
  }

  /// The topics to read: as asked, or the only one of their type.
  void chooseTopics(const BagTopics& topics) {
    auto by_type = topicsByType(*bag_);
    scan_topic_ =
        chooseTopic(path_, by_type[kLaserScanType], topics.scan_topic, kLaserScanType, "--scan-topic");
    const auto& odometry = by_type[kOdometryType];
    if (!topics.odom_topic.empty() || !odometry.empty())
      odom_topic_ = chooseTopic(path_, odometry, topics.odom_topic, kOdometryType, "--odom-topic");
    has_tf_ = !by_type[kTfType].empty();
    if (odom_topic_.empty() && !has_tf_)
      throw InputError(path_, 0, "no odometry: the bag has no nav_msgs/Odometry topic and no /tf");
  }

  /// One pass over the odometry and /tf: the odometry poses by stamp (Odometry messages, or else
  /// /tf from the odometry frame to the robot base) and the laser's mount on the base (/tf_static).
  void readOdometryAndMount() {
    std::string laser_frame;
    {
      rosbag::View first(*bag_, rosbag::TopicQuery(scan_topic_));
      for (const rosbag::MessageInstance& m : first) {
        if (const auto s = instantiateChecked<sensor_msgs::LaserScan>(m)) laser_frame = s->header.frame_id;
        break;
      }
    }
    std::vector<std::string> topics = {"/tf", "/tf_static"};
    if (!odom_topic_.empty()) topics.push_back(odom_topic_);
    std::map<std::string, std::pair<std::string, Pose2D>> parent_of;  // child -> (parent, pose in parent)
    std::vector<std::pair<double, geometry_msgs::TransformStamped>> tf;
    rosbag::View view(*bag_, rosbag::TopicQuery(topics));
    for (const rosbag::MessageInstance& m : view) {
      if (const auto o = instantiateChecked<nav_msgs::Odometry>(m)) {
        const auto& p = o->pose.pose;
        odometry_.push_back(
            {stampOf(o->header.stamp, m.getTime()), {p.position.x, p.position.y, yawOf(p.orientation)}});
        base_frame_ = o->child_frame_id;
        ++stats_.odometry_records;
      } else if (const auto t = instantiateChecked<tf2_msgs::TFMessage>(m)) {
        for (const auto& tr : t->transforms) {
          parent_of[tr.child_frame_id] = {tr.header.frame_id, planarPose(tr.transform)};
          if (odom_topic_.empty()) tf.emplace_back(stampOf(tr.header.stamp, m.getTime()), tr);
        }
      }
    }
    mount_ = mountOf(laser_frame, parent_of);
    if (odom_topic_.empty()) odometryFromTf(tf);
    std::stable_sort(odometry_.begin(), odometry_.end(),
                     [](const StampedPose& a, const StampedPose& b) { return a.t < b.t; });
    for (const auto& o : odometry_)
      if (!(std::abs(o.pose.x) <= kMaxCoordinate && std::abs(o.pose.y) <= kMaxCoordinate &&
            std::isfinite(o.pose.theta)))
        throw InputError(path_, 0,
                         "an odometry pose is not finite or beyond " + std::to_string(kMaxCoordinate) + " m");
    if (odometry_.empty()) throw InputError(path_, 0, "no odometry pose in " + params_odometry());
  }

  std::string params_odometry() const {
    return odom_topic_.empty() ? "/tf to the laser's base frame" : odom_topic_;
  }

  static double stampOf(const ros::Time& stamp, const ros::Time& received) {
    return stamp.isZero() ? received.toSec() : stamp.toSec();
  }

  /// The laser's pose on the robot base: the /tf_static chain from its frame up to the base frame.
  Pose2D mountOf(const std::string& laser_frame,
                 const std::map<std::string, std::pair<std::string, Pose2D>>& parent_of) {
    if (base_frame_.empty()) {
      // no Odometry message names the base: the laser's parent is taken as the base
      const auto p = parent_of.find(laser_frame);
      base_frame_ = p != parent_of.end() ? p->second.first : laser_frame;
    }
    Pose2D mount;
    std::string frame = laser_frame;
    for (int hop = 0; frame != base_frame_ && hop < 16; ++hop) {
      const auto p = parent_of.find(frame);
      if (p == parent_of.end()) {
        warn_(path_ + ": no transform from '" + base_frame_ + "' to the laser frame '" + laser_frame +
              "' in /tf_static: the laser is taken at the robot centre");
        return {};
      }
      mount = compose(p->second.second, mount);
      frame = p->second.first;
    }
    if (!(std::hypot(mount.x, mount.y) <= kMaxLaserOffset))
      throw InputError(
          path_, 0,
          "the laser sits more than " + std::to_string(kMaxLaserOffset) + " m from the robot centre");
    return mount;
  }

  /// Odometry from /tf: the transforms whose child is the base frame.
  void odometryFromTf(const std::vector<std::pair<double, geometry_msgs::TransformStamped>>& tf) {
    for (const auto& [t, tr] : tf)
      if (tr.child_frame_id == base_frame_) {
        odometry_.push_back({t, planarPose(tr.transform)});
        ++stats_.odometry_records;
      }
  }

  /// The odometry at time t: the last pose at or before it (what the robot knew when the scan
  /// came; CARMEN loggers did the same: intel.clf's 13631 laser lines carry exactly the last ODOM
  /// line before them). Interpolating at the stamp instead puts intel's scans whose stamps are
  /// up to 0.9 s off (631 step back) at the wrong place: 0.478 m relation error against 0.019 m.
  /// Before the first pose: the first (counted).
  Pose2D odometryAt(double t) {
    const auto after = std::upper_bound(odometry_.begin(), odometry_.end(), t,
                                        [](double v, const StampedPose& a) { return v < a.t; });
    if (after == odometry_.begin()) {
      ++extrapolated_;
      return odometry_.front().pose;
    }
    return (after - 1)->pose;
  }

  void fill(Scan& scan, const sensor_msgs::LaserScan& msg, double received) {
    if (msg.ranges.size() > kMaxBeams)
      fail(std::to_string(msg.ranges.size()) + " beams, more than " + std::to_string(kMaxBeams));
    if (!std::isfinite(msg.angle_min) || !std::isfinite(msg.angle_increment) || msg.angle_increment == 0.0f ||
        std::abs(msg.angle_increment) * static_cast<double>(msg.ranges.size()) > 2.0 * M_PI + 1e-3)
      fail("scan geometry angle_min " + std::to_string(msg.angle_min) + ", angle_increment " +
           std::to_string(msg.angle_increment) + " is not a fan of at most 360 deg");
    scan.index = stats_.scans;
    scan.line = message_;
    scan.timestamp = stampOf(msg.header.stamp, ros::Time(received));
    checkTimestamp(scan.timestamp);
    scan.angle_min = msg.angle_min;
    scan.angle_increment = msg.angle_increment;
    scan.range_max = std::isfinite(msg.range_max)
                         ? std::min(msg.range_max, static_cast<float>(kMaxLaserRange))
                         : static_cast<float>(kMaxLaserRange);
    scan.ranges.assign(msg.ranges.begin(), msg.ranges.end());
    scan.hit.resize(scan.ranges.size());
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      const float r = scan.ranges[i];
      // ROS: readings outside [range_min, range_max] are no returns; scanners report range_max
      // (aces: 50 m) for none
      scan.hit[i] = std::isfinite(r) && r >= msg.range_min && r < scan.range_max ? 1 : 0;
    }
    scan.odometry = odometryAt(scan.timestamp);
    scan.sensor = compose(scan.odometry, mount_);
    ++stats_.scans;
    stats_.lines = message_;
  }

  void checkTimestamp(double t) {
    if (stats_.scans > 0 && t < last_timestamp_) {
      ++stats_.timestamp_regressions;
      std::ostringstream os;
      os.precision(17);
      if (last_timestamp_ - t > kMaxTimestampRegression) {
        os << "timestamp " << t << " goes back " << last_timestamp_ - t << " s from the previous scan's";
        fail(os.str());
      }
      os << path_ << ": message " << message_ << ": timestamp " << t
         << " is earlier than the previous scan's " << last_timestamp_ << "; kept in bag order";
      warn_(os.str());
    }
    last_timestamp_ = t;
  }

  struct StampedPose {
    double t;
    Pose2D pose;
  };

  std::string path_;
  BagPool::Lease bag_ = BagPool::lend();
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  std::string scan_topic_, odom_topic_, base_frame_;
  bool has_tf_ = false;
  std::vector<StampedPose> odometry_;
  Pose2D mount_;
  std::size_t message_ = 0, extrapolated_ = 0;
  double last_timestamp_ = 0.0;
  LogStats stats_;
  std::map<std::string, std::string> params_;
  WarningHandler warn_;
};

Eigen::Isometry3d isometryOf(const geometry_msgs::Vector3& t, const geometry_msgs::Quaternion& q) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).normalized().toRotationMatrix();
  pose.translation() = Eigen::Vector3d(t.x, t.y, t.z);
  return pose;
}

}  // namespace

/// \brief A ROS 1 bag's sensor_msgs/PointCloud2 messages as clouds in the sensor frame with the
/// sensor's pose: the odometry (nav_msgs/Odometry, or /tf to the base) last at or before the cloud's
/// stamp, composed with the /tf_static chain from the cloud's frame to the base (3D).
class CloudBag {
 public:
  CloudBag(const std::string& path, const BagTopics& topics) : path_(path) {
    checkBag(path);
    try {
      bag_->open(path, rosbag::bagmode::Read);
      auto by_type = topicsByType(*bag_);
      cloud_topic_ =
          chooseTopic(path_, by_type[kPointCloud2Type], topics.scan_topic, kPointCloud2Type, "--scan-topic");
      if (!topics.odom_topic.empty() || !by_type[kOdometryType].empty())
        odom_topic_ =
            chooseTopic(path_, by_type[kOdometryType], topics.odom_topic, kOdometryType, "--odom-topic");
      if (odom_topic_.empty() && by_type[kTfType].empty())
        throw InputError(path_, 0, "no odometry: the bag has no nav_msgs/Odometry topic and no /tf");
      readOdometryAndMount();
      view_ = std::make_unique<rosbag::View>(*bag_, rosbag::TopicQuery(cloud_topic_));
      it_ = view_->begin();
    } catch (const rosbag::BagException& e) {
      throw InputError(path_, 0, std::string("not a readable ROS 1 bag: ") + e.what());
    } catch (const ros::Exception& e) {
      throw InputError(path_, 0, std::string("a message cannot be read: ") + e.what());
    }
  }

  bool next(Cloud& cloud, double& stamp) {
    try {
      while (it_ != view_->end()) {
        checkInterrupt();
        const rosbag::MessageInstance& m = *it_;
        ++message_;
        const auto msg = instantiateChecked<sensor_msgs::PointCloud2>(m);
        const ros::Time received = m.getTime();
        ++it_;
        if (!msg) continue;
        stamp = msg->header.stamp.isZero() ? received.toSec() : msg->header.stamp.toSec();
        fill(cloud, *msg, stamp);
        return true;
      }
    } catch (const rosbag::BagException& e) {
      throw InputError(path_, message_, std::string("cloud message cannot be read: ") + e.what());
    } catch (const ros::Exception& e) {
      throw InputError(path_, message_, std::string("cloud message cannot be read: ") + e.what());
    }
    return false;
  }

 private:
  void fail(const std::string& problem) const {
    throw InputError(path_, message_, "message " + std::to_string(message_) + ": " + problem);
  }

  void readOdometryAndMount() {
    std::string sensor_frame;
    {
      rosbag::View first(*bag_, rosbag::TopicQuery(cloud_topic_));
      for (const rosbag::MessageInstance& m : first) {
        if (const auto c = instantiateChecked<sensor_msgs::PointCloud2>(m)) sensor_frame = c->header.frame_id;
        break;
      }
    }
    std::vector<std::string> topics = {"/tf", "/tf_static"};
    if (!odom_topic_.empty()) topics.push_back(odom_topic_);
    std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> parent_of;
    std::vector<std::pair<double, geometry_msgs::TransformStamped>> tf;
    rosbag::View view(*bag_, rosbag::TopicQuery(topics));
    for (const rosbag::MessageInstance& m : view) {
      const auto when = [&](const ros::Time& t) { return t.isZero() ? m.getTime().toSec() : t.toSec(); };
      if (const auto o = instantiateChecked<nav_msgs::Odometry>(m)) {
        const auto& p = o->pose.pose;
        geometry_msgs::Vector3 t;
        t.x = p.position.x, t.y = p.position.y, t.z = p.position.z;
        odometry_.emplace_back(when(o->header.stamp), isometryOf(t, p.orientation));
        base_frame_ = o->child_frame_id;
      } else if (const auto msg = instantiateChecked<tf2_msgs::TFMessage>(m)) {
        for (const auto& tr : msg->transforms) {
          parent_of[tr.child_frame_id] = {tr.header.frame_id,
                                          isometryOf(tr.transform.translation, tr.transform.rotation)};
          if (odom_topic_.empty()) tf.emplace_back(when(tr.header.stamp), tr);
        }
      }
    }
    if (base_frame_.empty()) {  // no Odometry names the base: the sensor's parent is taken as it
      const auto p = parent_of.find(sensor_frame);
      base_frame_ = p != parent_of.end() ? p->second.first : sensor_frame;
    }
    int hops = 0;
    for (std::string frame = sensor_frame; frame != base_frame_;) {
      const auto p = parent_of.find(frame);
      if (p == parent_of.end()) {
        std::cerr << "landscape: warning: " << path_ << ": no transform from '" << base_frame_
                  << "' to the sensor frame '" << sensor_frame
                  << "': the sensor is taken at the robot centre\n";
        mount_ = Eigen::Isometry3d::Identity();
        break;
      }
      mount_ = p->second.second * mount_;
      frame = p->second.first;
      if (++hops > 16) throw InputError(path_, 0, "the /tf_static chain to the sensor frame is a loop");
    }
    if (!(mount_.translation().norm() <= kMaxLaserOffset))
      throw InputError(
          path_, 0,
          "the sensor sits more than " + std::to_string(kMaxLaserOffset) + " m from the robot centre");
    if (odom_topic_.empty())
      for (const auto& [t, tr] : tf)
        if (tr.child_frame_id == base_frame_)
          odometry_.emplace_back(t, isometryOf(tr.transform.translation, tr.transform.rotation));
    std::stable_sort(odometry_.begin(), odometry_.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& o : odometry_)
      if (!(o.second.translation().cwiseAbs().maxCoeff() <= kMaxCoordinate) || !o.second.matrix().allFinite())
        throw InputError(path_, 0,
                         "an odometry pose is not finite or beyond " + std::to_string(kMaxCoordinate) + " m");
    if (odometry_.empty())
      throw InputError(
          path_, 0,
          "no odometry pose in " + (odom_topic_.empty() ? "/tf to the sensor's base frame" : odom_topic_));
  }

  /// The odometry last at or before t (before the first pose: the first), as for laser scans.
  const Eigen::Isometry3d& odometryAt(double t) const {
    const auto after = std::upper_bound(odometry_.begin(), odometry_.end(), t,
                                        [](double v, const auto& a) { return v < a.first; });
    return after == odometry_.begin() ? odometry_.front().second : (after - 1)->second;
  }

  /// The offset of the FLOAT32 field `name` in each point, or -1 when the cloud has none.
  long fieldOffset(const sensor_msgs::PointCloud2& msg, const char* name, bool required) const {
    for (const auto& f : msg.fields) {
      if (f.name != name) continue;
      if (f.datatype != sensor_msgs::PointField::FLOAT32 || f.count != 1 || f.offset > msg.point_step ||
          msg.point_step - f.offset < 4)
        fail(std::string("field '") + name + "' is not one FLOAT32 inside the point");
      return static_cast<long>(f.offset);
    }
    if (required) fail(std::string("the cloud has no '") + name + "' field");
    return -1;
  }

  void fill(Cloud& cloud, const sensor_msgs::PointCloud2& msg, double stamp) {
    if (msg.is_bigendian) fail("a big-endian cloud");
    const std::uint64_t points = static_cast<std::uint64_t>(msg.width) * msg.height;
    if (points > kMaxCloudPoints)
      fail(std::to_string(points) + " points, more than " + std::to_string(kMaxCloudPoints));
    if (msg.point_step == 0 ||
        static_cast<std::uint64_t>(msg.row_step) < static_cast<std::uint64_t>(msg.width) * msg.point_step ||
        static_cast<std::uint64_t>(msg.row_step) * msg.height > msg.data.size())
      fail("point_step " + std::to_string(msg.point_step) + ", row_step " + std::to_string(msg.row_step) +
           " and " + std::to_string(msg.width) + " x " + std::to_string(msg.height) +
           " points do not fit its " + std::to_string(msg.data.size()) + " bytes");
    const long x = fieldOffset(msg, "x", true), y = fieldOffset(msg, "y", true),
               z = fieldOffset(msg, "z", true);
    const long intensity = fieldOffset(msg, "intensity", false);
    const auto at = [&](const std::uint8_t* point, long offset) {
      float v;
      std::memcpy(&v, point + offset, 4);
      return v;
    };
    cloud.clear();
    cloud.reserve(points);
    for (std::uint32_t row = 0; row < msg.height; ++row)
      for (std::uint32_t col = 0; col < msg.width; ++col) {
        const std::uint8_t* point = msg.data.data() + static_cast<std::size_t>(row) * msg.row_step +
                                    static_cast<std::size_t>(col) * msg.point_step;
        BeamPoint p;
        p.x = at(point, x), p.y = at(point, y), p.z = at(point, z);
        p.beam = row * msg.width + col;  // the point's index in the message
        p.intensity = intensity >= 0 ? at(point, intensity) : 0.0f;
        // organised clouds mark no-returns NaN, some drivers put them at the origin
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
            p.getVector3fMap().squaredNorm() < 1e-6f ||
            !(p.getVector3fMap().cwiseAbs().maxCoeff() <= kMaxLaserRange))
          continue;
        cloud.push_back(p);
      }
    cloud.width = static_cast<std::uint32_t>(cloud.size());
    cloud.height = 1;
    cloud.is_dense = true;
    const Eigen::Isometry3f sensor = (odometryAt(stamp) * mount_).cast<float>();
    cloud.sensor_origin_ =
        Eigen::Vector4f(sensor.translation().x(), sensor.translation().y(), sensor.translation().z(), 0.0f);
    cloud.sensor_orientation_ = Eigen::Quaternionf(sensor.linear()).normalized();
  }

  std::string path_;
  BagPool::Lease bag_ = BagPool::lend();
  std::unique_ptr<rosbag::View> view_;
  rosbag::View::iterator it_;
  std::string cloud_topic_, odom_topic_, base_frame_;
  std::vector<std::pair<double, Eigen::Isometry3d>> odometry_;
  Eigen::Isometry3d mount_ = Eigen::Isometry3d::Identity();
  std::size_t message_ = 0;
};

std::unique_ptr<LogReader> openRosBag(const std::string& path, const BagTopics& topics) {
  return std::make_unique<RosBagReader>(path, topics);
}

bool bagHoldsClouds(const std::string& path, const BagTopics& topics) {
  checkBag(path);
  BagPool::Lease bag = BagPool::lend();
  try {
    bag->open(path, rosbag::bagmode::Read);
    auto by_type = topicsByType(*bag);
    const auto& clouds = by_type[kPointCloud2Type];
    if (!topics.scan_topic.empty())
      return std::find(clouds.begin(), clouds.end(), topics.scan_topic) != clouds.end();
    return !clouds.empty() && by_type[kLaserScanType].empty();
  } catch (const rosbag::BagException& e) {
    throw InputError(path, 0, std::string("not a readable ROS 1 bag: ") + e.what());
  } catch (const ros::Exception& e) {
    throw InputError(path, 0, std::string("a message cannot be read: ") + e.what());
  }
}

CloudBagReader::CloudBagReader(const std::string& path, const BagTopics& topics)
    : bag_(std::make_unique<CloudBag>(path, topics)) {}

CloudBagReader::~CloudBagReader() = default;

bool CloudBagReader::next(Cloud& cloud, double& stamp) { return bag_->next(cloud, stamp); }

}  // namespace landscape
