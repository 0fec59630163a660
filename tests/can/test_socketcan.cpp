// test_socketcan.cpp — the SocketCAN driver's fault handling, with scripted system calls.
//
// The kernel's answers that vcan cannot produce on demand (ENOBUFS, EINTR,
// ENETDOWN, kernel drop counts, error frames of every class) are scripted
// through SysCalls; the driver's counters and return values must follow.
#include <doctest/doctest.h>

#include <errno.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <poll.h>
#include <sys/socket.h>

#include <cstring>
#include <deque>
#include <limits>
#include <vector>

#include "slicegrasp/drivers/socketcan.hpp"

using namespace slicegrasp;

namespace {

struct RxItem {
  int err = 0;                 // != 0: recvmsg fails with this errno
  can_frame frame{};
  long size = sizeof(can_frame);
  std::int64_t stamp_ns = -1;  // >= 0: SO_TIMESTAMPNS cmsg
  long ovfl = -1;              // >= 0: SO_RXQ_OVFL cmsg
};

struct Fake {
  std::int64_t now = 1000000000;
  bool up = true;
  int sockets = 0, closes = 0, binds = 0;
  std::deque<RxItem> rx;
  std::deque<int> write_errors;  // errno per write, then success
  std::vector<can_frame> written;
  std::vector<can_filter> filters;
  bool filters_set = false;
  int polls = 0;
  int frame_at_poll = -1;  // >= 0: a data frame arrives during that poll (a wait that ends)
} g;

int f_socket(int, int, int) { ++g.sockets; return 42; }
int f_bind(int, const void*, unsigned) { ++g.binds; return 0; }
int f_setsockopt(int, int level, int name, const void* v, unsigned len) {
  if (level == SOL_CAN_RAW && name == CAN_RAW_FILTER) {
    g.filters.assign(static_cast<const can_filter*>(v), static_cast<const can_filter*>(v) + len / sizeof(can_filter));
    g.filters_set = true;
  }
  return 0;
}
int f_close(int) { ++g.closes; return 0; }
RxItem data_frame(std::uint32_t id, std::uint8_t len);

int f_poll(pollfd* p, unsigned long, int timeout_ms) {
  if (g.polls++ == g.frame_at_poll) g.rx.push_back(data_frame(0x123, 2));
  if (!g.rx.empty()) {
    p->revents = POLLIN;
    return 1;
  }
  g.now += std::int64_t(timeout_ms) * 1000000;
  return 0;
}
long f_recvmsg(int, msghdr* m, int) {
  if (g.rx.empty()) {
    errno = EAGAIN;
    return -1;
  }
  RxItem it = g.rx.front();
  g.rx.pop_front();
  if (it.err) {
    errno = it.err;
    return -1;
  }
  std::memcpy(m->msg_iov[0].iov_base, &it.frame, sizeof it.frame);
  std::size_t used = 0;
  auto* base = static_cast<unsigned char*>(m->msg_control);
  if (it.stamp_ns >= 0) {
    auto* c = reinterpret_cast<cmsghdr*>(base + used);
    c->cmsg_level = SOL_SOCKET;
    c->cmsg_type = SO_TIMESTAMPNS;
    c->cmsg_len = CMSG_LEN(sizeof(timespec));
    timespec ts{static_cast<time_t>(it.stamp_ns / 1000000000), static_cast<long>(it.stamp_ns % 1000000000)};
    std::memcpy(CMSG_DATA(c), &ts, sizeof ts);
    used += CMSG_SPACE(sizeof(timespec));
  }
  if (it.ovfl >= 0) {
    auto* c = reinterpret_cast<cmsghdr*>(base + used);
    c->cmsg_level = SOL_SOCKET;
    c->cmsg_type = SO_RXQ_OVFL;
    c->cmsg_len = CMSG_LEN(sizeof(std::uint32_t));
    const auto v = static_cast<std::uint32_t>(it.ovfl);
    std::memcpy(CMSG_DATA(c), &v, sizeof v);
    used += CMSG_SPACE(sizeof(std::uint32_t));
  }
  m->msg_controllen = used;
  return it.size;
}
long f_write(int, const void* b, unsigned long n) {
  if (!g.write_errors.empty()) {
    errno = g.write_errors.front();
    g.write_errors.pop_front();
    return -1;
  }
  can_frame f;
  std::memcpy(&f, b, sizeof f);
  g.written.push_back(f);
  return static_cast<long>(n);
}
int f_ifindex(const char* name, bool* up) {
  if (std::strcmp(name, "vcan0") != 0) return 0;
  *up = g.up;
  return 3;
}
std::int64_t f_now() { return g.now; }
void f_sleep(std::int64_t ns) { g.now += ns; }

const drivers::SysCalls kFake{f_socket, f_bind, f_setsockopt, f_close, f_poll,
                              f_recvmsg, f_write, f_ifindex, f_now, f_sleep};

RxItem data_frame(std::uint32_t id, std::uint8_t len) {
  RxItem it;
  it.frame.can_id = id;
  it.frame.can_dlc = len;
  for (int i = 0; i < 8; ++i) it.frame.data[i] = static_cast<std::uint8_t>(i + 1);
  return it;
}
RxItem error_frame(std::uint32_t cls, std::uint8_t d1 = 0, std::uint8_t tec = 0, std::uint8_t rec = 0) {
  RxItem it;
  it.frame.can_id = CAN_ERR_FLAG | cls;
  it.frame.can_dlc = CAN_ERR_DLC;
  it.frame.data[1] = d1;
  it.frame.data[6] = tec;
  it.frame.data[7] = rec;
  return it;
}

struct Fixture {
  drivers::SocketCan can{kFake};
  Fixture() {
    g = Fake{};
    drivers::SocketCanOptions o;
    REQUIRE(can.open(o) == hal::Status::kOk);
  }
};

}  // namespace

TEST_CASE("open: argument checks, missing interface, options") {
  g = Fake{};
  drivers::SocketCan can{kFake};
  drivers::SocketCanOptions o;
  o.interface = "a-name-longer-than-15";
  CHECK(can.open(o) == hal::Status::kInvalidArgument);
  o.interface = "";
  CHECK(can.open(o) == hal::Status::kInvalidArgument);
  o.interface = "can7";
  CHECK(can.open(o) == hal::Status::kNetworkDown);
  CHECK(can.bus_state() == hal::BusState::kDown);
  hal::CanFrame f;
  CHECK(can.send(f, 0) == hal::Status::kNetworkDown);
  o.interface = "vcan0";
  CHECK(can.open(o) == hal::Status::kOk);
  CHECK(can.is_open());
  CHECK(g.binds == 1);
  REQUIRE(g.filters_set);  // the default filter: accept every standard and extended frame
  REQUIRE(g.filters.size() == 1);
  CHECK((g.filters[0].can_mask & CAN_SFF_MASK) == 0);
}

TEST_CASE("ENOBUFS: retried until the deadline, then dropped and counted; never a spin") {
  Fixture fx;
  hal::CanFrame f;
  f.id = 0x24;
  f.len = 8;
  g.write_errors = {ENOBUFS, ENOBUFS, EAGAIN};
  const std::int64_t t0 = g.now;
  CHECK(fx.can.send(f, 5000000) == hal::Status::kOk);
  CHECK(fx.can.counters().tx_queue_full == 3);
  CHECK(fx.can.counters().tx_dropped == 0);
  CHECK(g.now - t0 == 3 * 100000);  // three 100 us pauses
  REQUIRE(g.written.size() == 1);
  CHECK(g.written[0].can_id == 0x24);

  g.write_errors.assign(100000, ENOBUFS);
  const std::int64_t t1 = g.now;
  CHECK(fx.can.send(f, 1000000) == hal::Status::kTxQueueFull);
  CHECK(g.now - t1 >= 1000000);
  CHECK(g.now - t1 < 1200000);
  CHECK(fx.can.counters().tx_dropped == 1);
  CHECK(fx.can.send(f, 0) == hal::Status::kTxQueueFull);  // no wait at all
  CHECK(fx.can.counters().tx_dropped == 2);
  g.write_errors.clear();

  g.write_errors = {EINTR};
  CHECK(fx.can.send(f, 0) == hal::Status::kOk);
  CHECK(fx.can.counters().interrupted == 1);
  g.write_errors = {EIO};
  CHECK(fx.can.send(f, 0) == hal::Status::kIo);
  CHECK(fx.can.counters().io_errors == 1);
}

TEST_CASE("error frames: bus-off, error-passive, warning, back to active, restarted and the rest") {
  Fixture fx;
  hal::CanFrame out;
  g.rx.push_back(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_WARNING, 100, 0));
  g.rx.push_back(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_PASSIVE, 100, 130));
  CHECK(fx.can.receive(&out, 0) == hal::Status::kTimeout);  // error frames are not returned
  CHECK(fx.can.counters().error_warning == 1);
  CHECK(fx.can.counters().error_passive == 1);
  CHECK(fx.can.bus_state() == hal::BusState::kPassive);
  CHECK(fx.can.rx_error_count() == 130);
  g.rx.push_back(error_frame(CAN_ERR_BUSOFF, 0, 255, 0));
  CHECK(fx.can.receive(&out, 0) == hal::Status::kTimeout);
  CHECK(fx.can.bus_state() == hal::BusState::kBusOff);
  CHECK(fx.can.counters().bus_off == 1);
  hal::CanFrame f;
  CHECK(fx.can.send(f, 0) == hal::Status::kBusOff);
  CHECK(fx.can.counters().tx_rejected_bus_off == 1);
  g.rx.push_back(error_frame(CAN_ERR_RESTARTED));
  CHECK(fx.can.receive(&out, 0) == hal::Status::kTimeout);
  CHECK(fx.can.bus_state() == hal::BusState::kActive);
  CHECK(fx.can.counters().restarted == 1);
  CHECK(fx.can.send(f, 0) == hal::Status::kOk);
  g.rx.push_back(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW));
  g.rx.push_back(error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_ACTIVE));
  g.rx.push_back(error_frame(CAN_ERR_ACK | CAN_ERR_PROT | CAN_ERR_LOSTARB | CAN_ERR_TX_TIMEOUT | CAN_ERR_BUSERROR | CAN_ERR_TRX));
  CHECK(fx.can.receive(&out, 0) == hal::Status::kTimeout);
  const auto& c = fx.can.counters();
  CHECK(c.controller_overflow == 1);
  CHECK(c.back_to_active == 1);
  CHECK(c.ack_errors == 1);
  CHECK(c.protocol_errors == 1);
  CHECK(c.lost_arbitration == 1);
  CHECK(c.tx_timeouts == 1);
  CHECK(c.bus_errors == 1);
  CHECK(c.transceiver_errors == 1);
  CHECK(c.rx_error_frames == 7);
  // a bus-off without RESTARTED (some drivers): the next data frame shows the controller is back
  g.rx.push_back(error_frame(CAN_ERR_BUSOFF));
  g.rx.push_back(data_frame(0x27, 8));
  CHECK(fx.can.receive(&out, 0) == hal::Status::kOk);
  CHECK(fx.can.bus_state() == hal::BusState::kActive);
}

TEST_CASE("receive: kernel timestamps, the socket's drop counter, odd frames") {
  Fixture fx;
  RxItem a = data_frame(0x24, 8);
  a.stamp_ns = 1234500000123;
  a.ovfl = 5;
  RxItem b = data_frame(0x25 | CAN_EFF_FLAG, 3);
  b.ovfl = 9;
  RxItem rtr = data_frame(0x26 | CAN_RTR_FLAG, 0);
  RxItem shortf = data_frame(0x26, 8);
  shortf.size = 10;
  RxItem fd = data_frame(0x26, 8);
  fd.size = CANFD_MTU;
  RxItem badlen = data_frame(0x26, 12);
  g.rx = {a, rtr, shortf, fd, badlen, b};
  hal::CanFrame out;
  REQUIRE(fx.can.receive(&out, 0) == hal::Status::kOk);
  CHECK(out.id == 0x24);
  CHECK(!out.extended);
  CHECK(out.len == 8);
  CHECK(out.data[7] == 8);
  CHECK(out.timestamp_ns == 1234500000123);
  CHECK(fx.can.counters().rx_kernel_drops == 5);
  REQUIRE(fx.can.receive(&out, 0) == hal::Status::kOk);
  CHECK(out.id == 0x25);
  CHECK(out.extended);
  CHECK(out.len == 3);
  CHECK(fx.can.counters().rx_kernel_drops == 9);  // 5, then 4 more
  CHECK(fx.can.counters().rx_rtr_frames == 1);
  CHECK(fx.can.counters().short_frames == 2);
  CHECK(fx.can.counters().rx_fd_frames == 1);
  CHECK(fx.can.counters().rx_frames == 2);
  // a timeout waits for the caller's time, no longer
  const std::int64_t t0 = g.now;
  CHECK(fx.can.receive(&out, 3000000) == hal::Status::kTimeout);
  CHECK(g.now - t0 >= 3000000);
  CHECK(g.now - t0 < 5000000);
  g.rx.push_back(RxItem{EINTR});
  g.rx.push_back(data_frame(0x24, 1));
  CHECK(fx.can.receive(&out, 0) == hal::Status::kOk);
  CHECK(fx.can.counters().interrupted == 1);
}

TEST_CASE("interface down: ENETDOWN closes the socket, calls report it, the driver reopens when it is up") {
  Fixture fx;
  hal::CanFilter flt[2] = {{0x020, 0x7E0, false}, {0x1ABCDE, 0x1FFFFFFF, true}};
  REQUIRE(fx.can.set_filters(flt, 2) == hal::Status::kOk);
  g.rx.push_back(RxItem{ENETDOWN});
  hal::CanFrame out;
  CHECK(fx.can.receive(&out, 0) == hal::Status::kNetworkDown);
  CHECK(fx.can.bus_state() == hal::BusState::kDown);
  CHECK(fx.can.counters().network_down == 1);
  CHECK(g.closes == 1);
  g.up = false;
  const std::int64_t t0 = g.now;
  CHECK(fx.can.receive(&out, 500000000) == hal::Status::kNetworkDown);  // waits, rechecking, no spin
  CHECK(g.now - t0 >= 500000000);
  CHECK(fx.can.counters().reconnects == 0);
  g.up = true;
  g.filters.clear();
  g.now += 200000000;
  g.rx.push_back(data_frame(0x24, 8));
  CHECK(fx.can.receive(&out, 0) == hal::Status::kOk);
  CHECK(fx.can.counters().reconnects == 1);
  CHECK(g.sockets == 2);
  REQUIRE(g.filters.size() == 2);  // the filters came back with the socket
  CHECK(g.filters[0].can_id == 0x020);
  CHECK(g.filters[0].can_mask == (0x7E0u | CAN_EFF_FLAG | CAN_RTR_FLAG));
  CHECK(g.filters[1].can_id == (0x1ABCDEu | CAN_EFF_FLAG));
  g.write_errors = {ENODEV};
  hal::CanFrame f;
  CHECK(fx.can.send(f, 0) == hal::Status::kNetworkDown);
  CHECK(fx.can.counters().network_down == 2);
}

TEST_CASE("filters and frames: limits are errors") {
  Fixture fx;
  hal::CanFilter many[17];
  CHECK(fx.can.set_filters(many, 17) == hal::Status::kCapacityExceeded);
  hal::CanFilter bad{0x800, 0x7FF, false};
  CHECK(fx.can.set_filters(&bad, 1) == hal::Status::kInvalidArgument);
  CHECK(fx.can.set_filters(nullptr, 1) == hal::Status::kInvalidArgument);
  CHECK(fx.can.set_filters(nullptr, 0) == hal::Status::kOk);  // accept nothing
  CHECK(g.filters.empty());
  hal::CanFrame f;
  f.len = 9;
  CHECK(fx.can.send(f, 0) == hal::Status::kInvalidArgument);
  f.len = 8;
  f.id = 0x800;
  CHECK(fx.can.send(f, 0) == hal::Status::kInvalidArgument);
  f.extended = true;
  CHECK(fx.can.send(f, 0) == hal::Status::kOk);
  CHECK(g.written.back().can_id == (0x800u | CAN_EFF_FLAG));
  CHECK(fx.can.send(f, -1) == hal::Status::kInvalidArgument);
  CHECK(fx.can.receive(nullptr, 0) == hal::Status::kInvalidArgument);
  const std::uint8_t d[8] = {0, 0, 0, 0, 0, 0, 255, 0};
  CHECK(fx.can.send_error_frame(CAN_ERR_BUSOFF, d) == hal::Status::kOk);
  CHECK(g.written.back().can_id == (CAN_ERR_FLAG | CAN_ERR_BUSOFF));
  CHECK(fx.can.send_error_frame(CAN_ERR_FLAG, d) == hal::Status::kInvalidArgument);
}

TEST_CASE("a timeout of INT64_MAX waits for the frame or the free queue (the deadline does not wrap)") {
  Fixture fx;
  g.frame_at_poll = 3;  // after three empty polls of the longest slice
  hal::CanFrame f;
  CHECK(fx.can.receive(&f, std::numeric_limits<std::int64_t>::max()) == hal::Status::kOk);
  CHECK(f.id == 0x123);
  CHECK(g.polls == 4);
  g.write_errors = {ENOBUFS, ENOBUFS, ENOBUFS};
  hal::CanFrame out;
  out.id = 0x321;
  out.len = 1;
  CHECK(fx.can.send(out, std::numeric_limits<std::int64_t>::max()) == hal::Status::kOk);
  REQUIRE(g.written.size() == 1);
  CHECK(g.written[0].can_id == 0x321);
}
