#include "sonar_nn_mapping/io/rawlog.h"

#include <mrpt/io/CFileGZInputStream.h>
#include <mrpt/io/CFileGZOutputStream.h>
#include <mrpt/maps/CSimpleMap.h>
#include <mrpt/obs/CActionCollection.h>
#include <mrpt/obs/CActionRobotMovement2D.h>
#include <mrpt/obs/CObservationOdometry.h>
#include <mrpt/obs/CObservationRange.h>
#include <mrpt/obs/CSensoryFrame.h>
#include <mrpt/poses/CPose3DPDFGaussian.h>
#include <mrpt/serialization/CArchive.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <unistd.h>

#include "sonar_nn_mapping/common/error.h"
#include "sonar_nn_mapping/common/files.h"

namespace sonar_nn {
namespace {

using mrpt::obs::CObservationOdometry;
using mrpt::obs::CObservationRange;

mrpt::Clock::time_point stamp(double t) { return mrpt::Clock::fromDouble(kSimulationEpoch_s + t); }

CObservationRange::Ptr rangeObservation(const Firing& f, const RobotConfig& robot,
                                        const std::vector<SonarReading>& readings) {
  auto obs = CObservationRange::Create();
  obs->sensorLabel = kSonarLabel;
  obs->timestamp = stamp(f.t);
  obs->minSensorDistance = static_cast<float>(robot.range.min_m);
  obs->maxSensorDistance = static_cast<float>(robot.range.max_m);
  obs->sensorConeApperture = static_cast<float>(2.0 * robot.beam.main_lobe_half_angle_rad);
  for (const auto& r : readings) {
    const SonarMount& m = robot.sonars[r.sonar_index];
    CObservationRange::TMeasurement meas;
    meas.sensorID = static_cast<uint16_t>(m.id);
    meas.sensorPose = mrpt::math::TPose3D(m.x_m, m.y_m, 0.0, m.yaw_rad, 0.0, 0.0);
    meas.sensedDistance = static_cast<float>(r.range_m);
    obs->sensedData.push_back(meas);
  }
  return obs;
}

}  // namespace

void writeRunRawlog(const std::string& path, const SimulatedRun& run, const RobotConfig& robot) {
  replaceFileAtomically(path, [&](const std::string& tmp) {
    mrpt::io::CFileGZOutputStream out;
    if (!out.open(tmp)) throw std::runtime_error(path + ": cannot be opened for writing");
    auto archive = mrpt::serialization::archiveFrom(out);
    for (const auto& f : run.firings) {
      auto odo = CObservationOdometry::Create();
      odo->sensorLabel = kOdometryLabel;
      odo->timestamp = stamp(f.t);
      odo->odometry = mrpt::poses::CPose2D(f.odometry.x, f.odometry.y, f.odometry.phi);
      archive << *odo;
      archive << *rangeObservation(f, robot, f.readings);
    }
  });
}

void writeRunSimplemap(const std::string& path, const SimulatedRun& run, const RobotConfig& robot) {
  mrpt::maps::CSimpleMap map;
  for (const auto& f : run.firings) {
    auto sf = mrpt::obs::CSensoryFrame::Create();
    for (const auto& r : f.readings) sf->insert(rangeObservation(f, robot, {r}));
    auto pose = mrpt::poses::CPose3DPDFGaussian::Create();
    pose->mean = mrpt::poses::CPose3D(f.true_pose.x, f.true_pose.y, 0.0, f.true_pose.phi, 0.0, 0.0);
    map.insert(pose, sf);
  }
  replaceFileAtomically(path, [&](const std::string& tmp) {
    if (!map.saveToFile(tmp)) throw std::runtime_error(path + ": cannot be written");
  });
}

void writeTruthPath(const std::string& path, const SimulatedRun& run) {
  std::ostringstream out;
  out << "# t x y phi  (seconds since the run's start; metres; radians) - true robot poses\n";
  out << std::setprecision(10);
  for (const auto& f : run.firings) out << f.t << " " << f.true_pose.x << " " << f.true_pose.y << " " << f.true_pose.phi << "\n";
  writeFileAtomically(path, out.str());
}

namespace {

// MRPT's exceptions nest: a "==== MRPT exception ====" banner, then "Message: ..." for each
// object being parsed, innermost last. Says what failed in plain words.
std::string describeReadFailure(const std::string& what, bool nothing_read) {
  std::vector<std::string> messages;
  std::istringstream lines(what);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find("Message:");
    if (at == std::string::npos) continue;
    std::string m = line.substr(at + 8);
    m.erase(0, m.find_first_not_of(' '));
    messages.push_back(m);
  }
  if (messages.empty()) messages.push_back(what.substr(0, what.find('\n')));
  // The outermost object being parsed, when MRPT names it.
  std::string object;
  const std::string& outer = messages.front();
  const auto q1 = outer.find("typed object '");
  if (q1 != std::string::npos) {
    const auto q2 = outer.find('\'', q1 + 14);
    if (q2 != std::string::npos) object = outer.substr(q1 + 14, q2 - q1 - 14);
  }
  const std::string& inner = messages.back();
  const bool eof = inner.find("EOF") != std::string::npos || inner.find("Cannot read requested number of bytes") != std::string::npos;
  if (nothing_read) return "corrupt compressed data: the gzip stream cannot be decompressed here";
  if (eof) return "truncated: the file ends inside " + (object.empty() ? std::string("a record") : "a " + object);
  return "corrupt record" + (object.empty() ? std::string() : " (" + object + ")") + ": " + inner;
}

}  // namespace

std::vector<mrpt::obs::CObservation::Ptr> readRawlog(const std::string& path) {
  std::vector<mrpt::obs::CObservation::Ptr> observations;
  forEachRawlogObservation(path, [&](const mrpt::obs::CObservation::Ptr& o) { observations.push_back(o); });
  return observations;
}

void forEachRawlogObservation(const std::string& path, const std::function<void(const mrpt::obs::CObservation::Ptr&)>& visit) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  mrpt::io::CFileGZInputStream in;
  if (!in.open(path)) throw InputError(path + ": cannot be opened for reading");
  auto archive = mrpt::serialization::archiveFrom(in);
  mrpt::poses::CPose2D accumulated;
  CObservationOdometry::Ptr pending_odometry;  // from an action, waiting for its frame's time
  for (size_t record = 0;; ++record) {
    const uint64_t start = in.getPosition();
    mrpt::serialization::CSerializable::Ptr object;
    try {
      object = archive.ReadObject();
    } catch (const std::exception& e) {
      // A clean end of file stops before any byte of a new record, at the end of the
      // compressed stream; anything else is a truncated or corrupt record.
      if (in.getPosition() == start && in.checkEOF()) break;
      throw DamagedRawlogError(path + ": record " + std::to_string(record) + ": " + describeReadFailure(e.what(), in.getPosition() == start),
                               record);
    }
    if (auto obs = std::dynamic_pointer_cast<mrpt::obs::CObservation>(object)) {
      visit(obs);
    } else if (auto actions = std::dynamic_pointer_cast<mrpt::obs::CActionCollection>(object)) {
      if (auto move = actions->getBestMovementEstimation()) accumulated = accumulated + move->poseChange->getMeanVal();
      pending_odometry = CObservationOdometry::Create();
      pending_odometry->sensorLabel = kOdometryLabel;
      pending_odometry->odometry = accumulated;
    } else if (auto frame = std::dynamic_pointer_cast<mrpt::obs::CSensoryFrame>(object)) {
      if (pending_odometry) {
        if (frame->size() > 0) pending_odometry->timestamp = (*frame->begin())->timestamp;
        visit(pending_odometry);
        pending_odometry.reset();
      }
      for (const auto& o : *frame) visit(o);
    } else {
      throw DamagedRawlogError(path + ": record " + std::to_string(record) + ": unexpected object of class " +
                                   object->GetRuntimeClass()->className + " (not an observation, action or sensory frame)",
                               record);
    }
  }
  if (pending_odometry) visit(pending_odometry);
}

}  // namespace sonar_nn
