// SPDX-License-Identifier: MIT
// SocketCanJointBus over socketpair transports against emulated drivers: start-up (probe, limits, enable), the knee
// conversion on the wire, the reply-age watchdog, malformed/unknown frames, error frames (bus-off, error-passive),
// a full transmit queue, bus pacing, the IMU, shutdown, and no allocation in Read/Write.
#include "hal/socketcan/socketcan_joint_bus.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>

#include <atomic>
#include <thread>

#include "control/core/fault.hpp"
#include "firmware/alloc_counter/alloc_counter.hpp"
#include "firmware/loaders/can_topology_file.hpp"
#include "firmware/loaders/urdf_loader.hpp"
#include "tests/hal/socketcan/fake_robot.hpp"
#include "tests/support/test_paths.hpp"

namespace strider::hal::socketcan {
namespace {

constexpr int kLeftKnee = 3;    // actuated index of l_knee_fe_jd
constexpr int kLeftHipAa = 1;   // can0 id 2
constexpr int kNeck = 24;       // can4 id 1

// DRACO3's nominal stance (DESIGN.md §4) in actuated order: hip_fe -0.565, knee (jd) 0.565, ankle_fe -0.565,
// shoulder_aa +-0.523, elbow -1.57.
core::ActuatedVector Stance() {
  core::ActuatedVector q = core::ActuatedVector::Zero();
  for (const int leg : {0, 6}) {
    q(leg + 2) = -0.565;
    q(leg + 3) = 0.565;
    q(leg + 4) = -0.565;
  }
  q(13) = 0.523;
  q(19) = -0.523;
  q(15) = -1.57;
  q(21) = -1.57;
  return q;
}

class SocketCanJointBusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    desc_ = config::LoadUrdf(test::ModelPath());
    topo_ = firmware::LoadTopologyFile(test::SourcePath("firmware/params/can_topology.yaml"));
    BackendOptions o;
    o.probe_timeout_s = 1.0;
    o.probe_retry_s = 0.05;
    bus_ = std::make_unique<SocketCanJointBus>(topo_, desc_, o);
    fake_ = std::make_unique<test::FakeRobot>(topo_, bus_.get());
    const core::ActuatedVector q = Stance();
    for (int a = 0; a < core::kNumActuated; ++a) fake_->state(a).q = q(a);
    imu_.quat_WI = Eigen::Vector4d(0, 0, 0, 1);
    imu_.a_I = core::Vec3(0, 0, 9.81);
  }

  // Runs Start() while a second thread plays the drivers and the IMU.
  StartReport StartWithDrivers() {
    std::atomic<bool> done{false};
    std::thread robot([&] {
      while (!done.load()) {
        fake_->Serve();
        fake_->SendImu(imu_);
        std::this_thread::yield();
      }
    });
    const StartReport r = bus_->Start();
    done.store(true);
    robot.join();
    return r;
  }

  // One bus cycle: command out, drivers answer (and the IMU), measurements in.
  core::Status Cycle(const core::JointCommandSet& cmd, core::JointSample* out, bool imu = true) {
    const core::Status w = bus_->Write(cmd);
    fake_->Serve();
    if (imu) fake_->SendImu(imu_);
    const core::Status r = bus_->Read(out);
    return w != core::Status::kOk ? w : r;
  }

  core::RobotDescription desc_;
  Topology topo_;
  std::unique_ptr<SocketCanJointBus> bus_;
  std::unique_ptr<test::FakeRobot> fake_;
  core::ImuSample imu_;
};

TEST_F(SocketCanJointBusTest, StartsProbesThenEnablesEveryDriver) {
  EXPECT_EQ(bus_->Write(core::JointCommandSet{}), core::Status::kNotInitialised);  // not before enable
  const StartReport r = StartWithDrivers();
  ASSERT_TRUE(r.ok) << r.Describe();
  EXPECT_TRUE(bus_->enabled());
  for (int a = 0; a < core::kNumActuated; ++a)
    EXPECT_EQ(fake_->driver(a).mode(), busim::DriverEmulator::Mode::kEnabled) << a;
  core::JointSample s;
  ASSERT_EQ(bus_->Read(&s), core::Status::kOk);
  const core::ActuatedVector q = Stance();
  for (int a = 0; a < core::kNumActuated; ++a) {
    EXPECT_NEAR(s.joint[static_cast<std::size_t>(a)].q, q(a), 1e-3) << a;  // knee: the actuator's 2 q_jd halved
    EXPECT_EQ(s.joint[static_cast<std::size_t>(a)].age_cycles, 0U);
    EXPECT_EQ(s.joint[static_cast<std::size_t>(a)].error_flags, 0);
  }
  core::ImuSample imu;
  EXPECT_EQ(bus_->Read(&imu), core::Status::kOk);
  EXPECT_NEAR(imu.a_I.z(), 9.81, 0.01);
}

TEST_F(SocketCanJointBusTest, StartNamesADriverThatNeverAnswers) {
  fake_->set_silent(kLeftHipAa, true);
  const StartReport r = StartWithDrivers();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.fault, core::FaultId::kReplyTimeout);
  ASSERT_EQ(r.silent.size(), 1U);
  EXPECT_EQ(r.silent[0], "l_hip_aa (can0 id 2)");
  EXPECT_FALSE(bus_->enabled());
  EXPECT_EQ(fake_->driver(0).mode(), busim::DriverEmulator::Mode::kDisabled);  // nobody was enabled
}

TEST_F(SocketCanJointBusTest, StartRefusesAPositionOutsideTheLimits) {
  fake_->state(kLeftKnee).q = 1.9;  // jd limit 1.527 (+0.05 margin)
  const StartReport r = StartWithDrivers();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.fault, core::FaultId::kJointPositionLimit);
  ASSERT_EQ(r.out_of_limits.size(), 1U);
  EXPECT_NE(r.out_of_limits[0].find("l_knee_fe_jd"), std::string::npos);
  EXPECT_FALSE(bus_->enabled());
}

TEST_F(SocketCanJointBusTest, StartRefusesADriverReportingAnError) {
  fake_->set_flags(kNeck, 0x01);
  const StartReport r = StartWithDrivers();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.fault, core::FaultId::kDriverError);
  ASSERT_EQ(r.driver_errors.size(), 1U);
  EXPECT_NE(r.driver_errors[0].find("neck_pitch (can4 id 1) flags 0x01"), std::string::npos) << r.driver_errors[0];
}

TEST_F(SocketCanJointBusTest, WritesTheKneeInActuatorUnits) {
  ASSERT_TRUE(StartWithDrivers().ok);
  core::JointCommandSet cmd;
  cmd.joint[kLeftKnee] = core::JointCommand{20.0, 0.5, 1.0, 800.0, 8.0};
  core::JointSample s;
  ASSERT_EQ(Cycle(cmd, &s), core::Status::kOk);
  const CanFrame& f = fake_->last_command(kLeftKnee);
  EXPECT_EQ(f.std_id(), 4U);  // can0 id 4
  EXPECT_TRUE(f.fd);
  EXPECT_EQ(f.fd_flags, CANFD_BRS);
  const DriverCommand& c = fake_->driver(kLeftKnee).last_command();
  EXPECT_NEAR(c.q_des, 1.0, 1e-4);   // 2 q_jd
  EXPECT_NEAR(c.qd_des, 2.0, 0.01);  // 2 qd_jd
  EXPECT_NEAR(c.tau_ff, 10.0, 0.03); // tau_jd / 2
  EXPECT_NEAR(c.kp, 200.0, 0.07);    // kp_jd / 4
  EXPECT_NEAR(c.kd, 2.0, 0.002);     // kd_jd / 4
}

TEST_F(SocketCanJointBusTest, CountsClippedCommands) {
  ASSERT_TRUE(StartWithDrivers().ok);
  core::JointCommandSet cmd;
  cmd.joint[kNeck].tau_ff = 50.0;  // neck range +-10 N m
  core::JointSample s;
  (void)Cycle(cmd, &s);
  EXPECT_EQ(bus_->stats(4).tx_clipped, 1U);
  EXPECT_NEAR(fake_->driver(kNeck).last_command().tau_ff, 10.0, 1e-9);
}

TEST_F(SocketCanJointBusTest, ReplyAgeCountsCommandsSinceTheLastReply) {
  ASSERT_TRUE(StartWithDrivers().ok);
  core::JointCommandSet cmd;
  core::JointSample s;
  ASSERT_EQ(Cycle(cmd, &s), core::Status::kOk);
  EXPECT_EQ(s.joint[kLeftHipAa].age_cycles, 0U);
  fake_->set_silent(kLeftHipAa, true);
  for (std::uint32_t k = 1; k <= 5; ++k) {
    (void)Cycle(cmd, &s);
    EXPECT_EQ(s.joint[kLeftHipAa].age_cycles, k);
    EXPECT_EQ(s.joint[0].age_cycles, 0U);
  }
  EXPECT_EQ(bus_->stats(0).missed_replies, 4U);  // the fifth miss is counted at the next write
  fake_->set_silent(kLeftHipAa, false);
  (void)Cycle(cmd, &s);
  EXPECT_EQ(s.joint[kLeftHipAa].age_cycles, 0U);
}

TEST_F(SocketCanJointBusTest, RejectsAndCountsMalformedAndUnknownFrames) {
  ASSERT_TRUE(StartWithDrivers().ok);
  core::JointSample s;
  (void)Cycle(core::JointCommandSet{}, &s);
  const BusStats before = bus_->stats(0);
  // Wrong length on a reply id: counted, the joint's data untouched.
  CanFrame shortf;
  shortf.id = ReplyId(2);
  shortf.len = 6;
  shortf.fd = true;
  fake_->SendRaw(0, shortf);
  // Wrong node byte in an otherwise valid reply.
  CanFrame wrong;
  wrong.id = ReplyId(2);
  wrong.len = 8;
  wrong.fd = true;
  wrong.data[0] = 0x83;  // node 3 on the reply id of node 2
  fake_->SendRaw(0, wrong);
  // Ids nobody on this bus owns: dropped by the (emulated kernel) filter before dispatch.
  CanFrame stranger;
  stranger.id = ReplyId(9);
  stranger.len = 8;
  stranger.fd = true;
  fake_->SendRaw(0, stranger);
  stranger.id = 0x555;
  fake_->SendRaw(0, stranger);
  // A message that is no frame at all (20 bytes).
  const std::uint8_t junk[20] = {};
  ASSERT_EQ(::send(fake_->end(0).fd(), junk, sizeof junk, MSG_DONTWAIT), 20);
  const double q_before = s.joint[kLeftHipAa].q;
  ASSERT_EQ(bus_->Read(&s), core::Status::kOk);
  const BusStats& after = bus_->stats(0);
  EXPECT_EQ(after.rx_malformed - before.rx_malformed, 3U);
  EXPECT_EQ(after.rx_replies, before.rx_replies);
  EXPECT_DOUBLE_EQ(s.joint[kLeftHipAa].q, q_before);
}

TEST_F(SocketCanJointBusTest, DispatchRejectsIdsThatPassAFilterButBelongToNobody) {
  // Filters are the first line; the dispatcher is the second (a misconfigured kernel filter, a shared socket).
  SocketCanJointBus bus(topo_, desc_);
  int fds[2];
  MakeSeqPacketPair(fds);
  auto host = std::make_unique<SeqPacketTransport>(fds[0], "can0", true);
  SeqPacketTransport peer(fds[1], "peer", true);
  SeqPacketTransport* raw = host.get();
  bus.Attach(0, std::move(host));
  const std::uint32_t wide[] = {ReplyId(1), ReplyId(9), 0x555};
  raw->SetFilters(wide, 3, kErrorMask);
  CanFrame f;
  f.len = 8;
  f.fd = true;
  f.id = ReplyId(9);
  ASSERT_EQ(peer.Send(f), core::Status::kOk);
  f.id = 0x555;
  ASSERT_EQ(peer.Send(f), core::Status::kOk);
  f.id = 0x7FF;  // outside the filter
  ASSERT_EQ(peer.Send(f), core::Status::kOk);
  core::JointSample s;
  (void)bus.Read(&s);
  EXPECT_EQ(bus.stats(0).rx_unknown_id, 2U);
  EXPECT_EQ(raw->filtered(), 1U);
}

TEST_F(SocketCanJointBusTest, BusOffIsLatchedAndTheBusIsNoLongerWritten) {
  ASSERT_TRUE(StartWithDrivers().ok);
  core::JointSample s;
  ASSERT_EQ(Cycle(core::JointCommandSet{}, &s), core::Status::kOk);
  fake_->SendRaw(1, MakeErrorFrame(CAN_ERR_BUSOFF, 0));
  EXPECT_EQ(bus_->Read(&s), core::Status::kIoError);
  EXPECT_EQ(bus_->stats(1).state, BusState::kBusOff);
  core::FaultSet faults;
  bus_->LatchFaults(42, &faults);
  ASSERT_TRUE(faults.has(core::FaultId::kBusOff));
  EXPECT_EQ(faults.first().id, core::FaultId::kBusOff);
  EXPECT_EQ(faults.record(core::FaultId::kBusOff).index, 1);
  EXPECT_EQ(faults.record(core::FaultId::kBusOff).cycle, 42U);
  const std::uint64_t tx = bus_->stats(1).tx_frames;
  (void)bus_->Write(core::JointCommandSet{});
  EXPECT_EQ(bus_->stats(1).tx_frames, tx);
  EXPECT_EQ(bus_->stats(1).tx_skipped, 6U);
  // A restart brings the bus back (the fault stays latched upstream).
  fake_->SendRaw(1, MakeErrorFrame(CAN_ERR_RESTARTED, 0));
  (void)bus_->Read(&s);
  EXPECT_EQ(bus_->stats(1).state, BusState::kErrorActive);
}

TEST_F(SocketCanJointBusTest, ErrorPassiveIsLatchedButTrafficContinues) {
  ASSERT_TRUE(StartWithDrivers().ok);
  core::JointSample s;
  fake_->SendRaw(2, MakeErrorFrame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE));
  EXPECT_EQ(Cycle(core::JointCommandSet{}, &s), core::Status::kOk);
  EXPECT_EQ(bus_->stats(2).state, BusState::kErrorPassive);
  core::FaultSet faults;
  bus_->LatchFaults(7, &faults);
  EXPECT_TRUE(faults.has(core::FaultId::kBusErrorPassive));
  EXPECT_EQ(faults.record(core::FaultId::kBusErrorPassive).index, 2);
  EXPECT_FALSE(faults.has(core::FaultId::kBusOff));
  // Warnings and TX timeouts are counted, not faults.
  fake_->SendRaw(2, MakeErrorFrame(CAN_ERR_TX_TIMEOUT | CAN_ERR_ACK, 0));
  (void)bus_->Read(&s);
  EXPECT_EQ(bus_->stats(2).tx_timeout, 1U);
  EXPECT_EQ(bus_->stats(2).ack_error, 1U);
}

TEST_F(SocketCanJointBusTest, AFullTransmitQueueIsCountedAndNeverBlocks) {
  ASSERT_TRUE(StartWithDrivers().ok);
  // Nobody serves the drivers now: the socketpair fills and send() returns EAGAIN.
  core::JointCommandSet cmd;
  core::Status last = core::Status::kOk;
  for (int i = 0; i < 20000 && last != core::Status::kWouldBlock; ++i) last = bus_->Write(cmd);
  EXPECT_EQ(last, core::Status::kWouldBlock);
  std::uint64_t wb = 0;
  for (int b = 0; b < bus_->num_buses(); ++b) wb += bus_->stats(b).tx_would_block;
  EXPECT_GT(wb, 0U);
}

TEST_F(SocketCanJointBusTest, BusPacingWaitsForLiveDriversOnly) {
  ASSERT_TRUE(StartWithDrivers().ok);
  core::JointSample s;
  ASSERT_EQ(Cycle(core::JointCommandSet{}, &s), core::Status::kOk);
  // All answer: the wait returns kOk.
  (void)bus_->Write(core::JointCommandSet{});
  fake_->Serve();
  fake_->SendImu(imu_);
  EXPECT_EQ(bus_->WaitForReplies(2'000'000'000), core::Status::kOk);
  // One driver goes silent: one timeout, then it is no longer waited for.
  fake_->set_silent(kNeck, true);
  (void)bus_->Write(core::JointCommandSet{});
  fake_->Serve();
  fake_->SendImu(imu_);
  EXPECT_EQ(bus_->WaitForReplies(20'000'000), core::Status::kTimeout);
  (void)bus_->Write(core::JointCommandSet{});
  fake_->Serve();
  fake_->SendImu(imu_);
  EXPECT_EQ(bus_->WaitForReplies(2'000'000'000), core::Status::kOk);
  EXPECT_EQ(bus_->wait_timeouts(), 1U);
  // The bus-paced clock advances by exactly the requested deadlines.
  BusPacedClock clock(*bus_, 20'000'000);
  EXPECT_EQ(clock.now_ns(), 0);
  (void)bus_->Write(core::JointCommandSet{});
  fake_->Serve();
  fake_->SendImu(imu_);
  clock.SleepUntil(1'000'000);
  EXPECT_EQ(clock.now_ns(), 1'000'000);
  EXPECT_EQ(clock.timeouts(), 0U);
}

TEST_F(SocketCanJointBusTest, ImuAgeTurnsIntoATimeoutAndAFault) {
  ASSERT_TRUE(StartWithDrivers().ok);
  core::JointSample s;
  core::ImuSample imu;
  ASSERT_EQ(Cycle(core::JointCommandSet{}, &s), core::Status::kOk);
  ASSERT_EQ(bus_->Read(&imu), core::Status::kOk);
  for (int k = 0; k < 3; ++k) (void)Cycle(core::JointCommandSet{}, &s, false);
  EXPECT_EQ(bus_->Read(&imu), core::Status::kOk);  // 3 cycles old: still usable
  core::FaultSet faults;
  bus_->LatchFaults(1, &faults);
  EXPECT_FALSE(faults.any());
  (void)Cycle(core::JointCommandSet{}, &s, false);
  EXPECT_EQ(bus_->Read(&imu), core::Status::kTimeout);
  bus_->LatchFaults(2, &faults);
  EXPECT_TRUE(faults.has(core::FaultId::kImuError));
}

TEST_F(SocketCanJointBusTest, ADriverErrorFlagReachesTheMeasurement) {
  ASSERT_TRUE(StartWithDrivers().ok);
  core::JointSample s;
  fake_->set_flags(kLeftKnee, Bit(DriverError::kOverCurrent));
  (void)Cycle(core::JointCommandSet{}, &s);
  EXPECT_EQ(s.joint[kLeftKnee].error_flags, Bit(DriverError::kOverCurrent));
  // A value at its range rail is flagged by the host.
  fake_->set_flags(kLeftKnee, 0);
  fake_->state(kLeftHipAa).q = 5.0;  // beyond the +-1.2 rad range: the driver's encoder field clips
  (void)Cycle(core::JointCommandSet{}, &s);
  EXPECT_EQ(s.joint[kLeftHipAa].error_flags, Bit(DriverError::kHostRangeRail));
  EXPECT_NEAR(s.joint[kLeftHipAa].q, 1.2, 1e-9);
}

TEST_F(SocketCanJointBusTest, ShutdownDampsThenDisables) {
  ASSERT_TRUE(StartWithDrivers().ok);
  std::atomic<bool> done{false};
  std::thread robot([&] {
    while (!done.load()) {
      fake_->Serve();
      std::this_thread::yield();
    }
  });
  BusPacedClock clock(*bus_, 50'000'000);
  core::ActuatedVector kd = core::ActuatedVector::Constant(1.0);
  const core::Status st = bus_->Shutdown(clock, 1'000'000, 5, kd);
  done.store(true);
  robot.join();
  EXPECT_EQ(st, core::Status::kOk);
  EXPECT_FALSE(bus_->enabled());
  for (int a = 0; a < core::kNumActuated; ++a) {
    EXPECT_EQ(fake_->driver(a).mode(), busim::DriverEmulator::Mode::kDisabled);
    EXPECT_EQ(fake_->driver(a).last_command().kp, 0.0) << a;  // the last impedance commands were damping
  }
  EXPECT_GT(fake_->driver(kLeftKnee).last_command().kd, 0.0);
  EXPECT_EQ(clock.now_ns(), 5'000'000);
}

TEST_F(SocketCanJointBusTest, ReadAndWriteDoNotAllocate) {
  ASSERT_TRUE(StartWithDrivers().ok);
  core::JointCommandSet cmd;
  for (int a = 0; a < core::kNumActuated; ++a) cmd.joint[static_cast<std::size_t>(a)] = core::JointCommand{1.0, 0.1, 0.0, 10.0, 0.5};
  core::JointSample s;
  core::ImuSample imu;
  core::FaultSet faults;
  for (int i = 0; i < 100; ++i) (void)Cycle(cmd, &s);  // warm-up
  firmware::ScopedAllocCount count;
  for (int i = 0; i < 10000; ++i) {
    (void)bus_->Write(cmd);
    {
      const firmware::ScopedAllocPause pause;  // the drivers stand in for another process
      fake_->Serve();
      fake_->SendImu(imu_);
    }
    (void)bus_->Read(&s);
    (void)bus_->Read(&imu);
    bus_->LatchFaults(static_cast<std::uint64_t>(i), &faults);
  }
  EXPECT_EQ(count.Stop(), 0U);
  EXPECT_FALSE(faults.any());
  EXPECT_EQ(s.joint[0].age_cycles, 0U);
}

}  // namespace
}  // namespace strider::hal::socketcan
