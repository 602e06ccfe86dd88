#include "ftdi_apt_model.hpp"

#include <linux/usbdevice_fs.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>
#include <umockdev.h>

namespace pinhole::test {

namespace {

constexpr std::uint8_t kStatus0 = 0x01;  // FTDI modem status: CTS... as a real FT232R idles
constexpr std::uint8_t kStatus1 = 0x60;  // line status: THRE | TEMT
constexpr std::size_t kPacket = 64;

// Device (18 bytes), configuration (9), interface (9), endpoints 0x81 and 0x02 (7 each).
// Upper-case: umockdev's parser only takes upper-case hex in N: lines.
const char* kDescriptors =
    "12010002000000400304F0FA000601020301"
    "09022000010100802D"
    "0904000002FFFFFF02"
    "0705810240000007050202400000";

void put16(std::vector<std::uint8_t>& v, std::uint16_t x) {
  v.push_back(static_cast<std::uint8_t>(x));
  v.push_back(static_cast<std::uint8_t>(x >> 8));
}
void put32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  for (int i = 0; i < 4; ++i) v.push_back(static_cast<std::uint8_t>(x >> (8 * i)));
}
std::uint16_t get16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }

struct Urb {
  UMockdevIoctlData* data = nullptr;  // owns a reference
  usbdevfs_urb* urb() const { return reinterpret_cast<usbdevfs_urb*>(data->data); }
  std::uint8_t* buffer() const { return static_cast<std::uint8_t*>(urb()->buffer); }
};

}  // namespace

// The testbed runs ioctl handlers on its own worker thread.
struct UsbTestbed::Impl {
  UMockdevTestbed* testbed = nullptr;
};

UsbTestbed::UsbTestbed() : impl_(std::make_unique<Impl>()) {
  const char* preload = std::getenv("LD_PRELOAD");
  if (!preload || !std::strstr(preload, "libumockdev-preload")) {
    throw std::runtime_error("not running under umockdev-wrapper (libumockdev-preload not in LD_PRELOAD)");
  }
  impl_->testbed = umockdev_testbed_new();
}

UsbTestbed::~UsbTestbed() { g_object_unref(impl_->testbed); }

struct FtdiAptDevice::State {
  mutable std::mutex mutex;
  AptModelBehaviour b;
  UMockdevIoctlBase* handler = nullptr;
  // host view
  std::vector<ControlRecord> vendor;
  std::vector<std::uint16_t> commands;
  std::vector<std::int32_t> targets;
  bool driver_bound = true;
  bool claimed = false;
  bool unplugged = false;
  int identifies = 0;
  int moves = 0;
  // controller
  std::int32_t position = 0;
  std::int32_t target = 0;
  enum class Motion { Idle, Moving, Homing } motion = Motion::Idle;
  int reads_left = 0;
  std::vector<std::uint8_t> rx;           // host-to-device bytes not yet parsed
  std::deque<std::uint8_t> tx;            // device-to-host bytes not yet sent
  std::deque<Urb> pending_in;             // IN transfers waiting for data
  std::deque<Urb> done;                   // completed, waiting to be reaped

  // --- APT ---------------------------------------------------------------
  void reply_short(std::uint16_t id, std::uint8_t p1 = 0, std::uint8_t p2 = 0) {
    const std::uint8_t m[6] = {static_cast<std::uint8_t>(id), static_cast<std::uint8_t>(id >> 8), p1, p2, 0x01, 0x50};
    tx.insert(tx.end(), m, m + 6);
  }
  void reply_long(std::uint16_t id, const std::vector<std::uint8_t>& data) {
    std::vector<std::uint8_t> m;
    put16(m, id);
    put16(m, static_cast<std::uint16_t>(data.size()));
    m.push_back(0x81);
    m.push_back(0x50);
    m.insert(m.end(), data.begin(), data.end());
    tx.insert(tx.end(), m.begin(), m.end());
  }
  std::vector<std::uint8_t> status_block(std::uint32_t bits) const {
    std::vector<std::uint8_t> d;
    put16(d, 1);
    put32(d, static_cast<std::uint32_t>(position));
    put16(d, 0);  // velocity
    put16(d, 0);  // reserved
    put32(d, bits);
    return d;
  }
  std::uint32_t status_bits() const {
    std::uint32_t bits = 0x80000000u;  // channel enabled
    if (motion == Motion::Moving) bits |= target >= position ? 0x10 : 0x20;
    if (motion == Motion::Homing) bits |= 0x200;
    return bits;
  }
  void maybe_status_update() {
    if (b.status_updates) reply_long(0x0491, status_block(status_bits()));
  }

  void handle_command(std::uint16_t id, std::uint8_t p1, const std::vector<std::uint8_t>& data) {
    commands.push_back(id);
    switch (id) {
      case 0x0005: {  // HW_REQ_INFO
        maybe_status_update();
        std::vector<std::uint8_t> d;
        put32(d, b.apt_serial);
        for (std::size_t i = 0; i < 8; ++i) d.push_back(i < b.model.size() ? static_cast<std::uint8_t>(b.model[i]) : 0);
        put16(d, 16);  // type
        d.insert(d.end(), {3, 0, 1, 0});  // firmware 1.0.3
        const std::string notes = "APT DC Motor Controller";
        for (std::size_t i = 0; i < 48; ++i) d.push_back(i < notes.size() ? static_cast<std::uint8_t>(notes[i]) : 0);
        d.insert(d.end(), 12, 0);
        put16(d, 1);  // hardware version
        put16(d, 0);  // mod state
        put16(d, 1);  // channels
        reply_long(0x0006, d);
        break;
      }
      case 0x0223: ++identifies; break;                     // MOD_IDENTIFY
      case 0x0210: case 0x0018: case 0x0012: case 0x0011: break;  // enable, no-flash, updates
      case 0x0411:                                          // MOT_REQ_POSCOUNTER
        maybe_status_update();
        if (b.garbage_position_reply) {
          const std::uint8_t junk[] = {0x12, 0x04, 0x06, 0x00, 0x7e, 0x50, 0xde, 0xad};
          tx.insert(tx.end(), junk, junk + sizeof junk);
        } else if (b.wrong_reply_to_position) {
          handle_command(0x0005, 0, {});
          commands.pop_back();
        } else {
          std::vector<std::uint8_t> d;
          put16(d, p1);
          put32(d, static_cast<std::uint32_t>(position));
          reply_long(0x0412, d);
        }
        break;
      case 0x0443:  // MOT_MOVE_HOME
        motion = Motion::Homing;
        reads_left = b.reads_per_move;
        break;
      case 0x0453: {  // MOT_MOVE_ABSOLUTE
        if (data.size() != 6) break;
        target = static_cast<std::int32_t>(data[2] | (data[3] << 8) | (data[4] << 16) |
                                           (static_cast<std::uint32_t>(data[5]) << 24));
        targets.push_back(target);
        ++moves;
        if (b.unplug_on_move && moves == b.unplug_on_move) {
          unplugged = true;
          return;
        }
        motion = Motion::Moving;
        reads_left = b.reads_per_move;
        break;
      }
      case 0x0465:  // MOT_MOVE_STOP
        if (motion != Motion::Idle) {
          motion = Motion::Idle;
          reply_long(0x0466, status_block(status_bits()));
        }
        break;
      default:
        break;  // a real controller ignores what it does not know
    }
  }

  void consume_out(const std::uint8_t* p, std::size_t n) {
    rx.insert(rx.end(), p, p + n);
    while (rx.size() >= 6) {
      const bool long_form = (rx[4] & 0x80) != 0;
      const std::size_t len = long_form ? get16(&rx[2]) : 0;
      if (rx.size() < 6 + len) return;
      std::vector<std::uint8_t> data(rx.begin() + 6, rx.begin() + 6 + static_cast<std::ptrdiff_t>(len));
      const std::uint16_t id = get16(&rx[0]);
      const std::uint8_t p1 = long_form ? 0 : rx[2];
      const bool addressed = (rx[4] & 0x7f) == 0x50 && rx[5] == 0x01;
      rx.erase(rx.begin(), rx.begin() + 6 + static_cast<std::ptrdiff_t>(len));
      if (addressed) handle_command(id, p1, data);
    }
  }

  void advance_motion() {
    if (motion == Motion::Idle || reads_left <= 0) return;
    if (--reads_left > 0) return;
    if (motion == Motion::Moving) {
      if (!b.complete_moves) return;
      position = target;
      motion = Motion::Idle;
      reply_long(0x0464, status_block(status_bits()));
    } else {
      position = 0;
      motion = Motion::Idle;
      reply_short(0x0444, 1);
    }
  }

  // --- USB ---------------------------------------------------------------
  // Fills an IN URB with packets of 2 status bytes + up to 62 data bytes.
  void fill_in(const Urb& u) {
    usbdevfs_urb* urb = u.urb();
    std::size_t at = 0;
    const std::size_t cap = static_cast<std::size_t>(urb->buffer_length);
    while (at + 2 <= cap && (at == 0 || !tx.empty())) {
      const std::size_t room = std::min(kPacket, cap - at) - 2;
      u.buffer()[at++] = kStatus0;
      u.buffer()[at++] = kStatus1;
      for (std::size_t i = 0; i < room && !tx.empty(); ++i) {
        u.buffer()[at++] = tx.front();
        tx.pop_front();
      }
      if (at % kPacket != 0) break;  // a short packet ends the transfer
    }
    urb->actual_length = static_cast<int>(at);
    urb->status = 0;
  }
  void serve_pending() {
    while (!pending_in.empty() && !tx.empty()) {
      fill_in(pending_in.front());
      done.push_back(pending_in.front());
      pending_in.pop_front();
    }
  }

  void control(usbdevfs_urb* urb, std::uint8_t* buf) {
    const std::uint8_t type = buf[0], req = buf[1];
    const std::uint16_t value = get16(buf + 2), index = get16(buf + 4), length = get16(buf + 6);
    std::uint8_t* data = buf + 8;
    urb->status = 0;
    urb->actual_length = 0;
    auto give = [&](const std::vector<std::uint8_t>& d) {
      const std::size_t n = std::min<std::size_t>(d.size(), length);
      std::memcpy(data, d.data(), n);
      urb->actual_length = static_cast<int>(n);
    };
    if (type == 0x80 && req == 0x06 && (value >> 8) == 0x03) {  // GET_DESCRIPTOR string
      const int i = value & 0xff;
      if (i == 0) return give({4, 3, 0x09, 0x04});
      const std::string s = i == 1 ? "Thorlabs" : i == 2 ? "APT DC Motor Controller" : i == 3 ? b.serial : "";
      if (s.empty()) {
        urb->status = -EPIPE;  // stall
        return;
      }
      std::vector<std::uint8_t> d = {static_cast<std::uint8_t>(2 + 2 * s.size()), 3};
      for (char c : s) {
        d.push_back(static_cast<std::uint8_t>(c));
        d.push_back(0);
      }
      return give(d);
    }
    if (type == 0x40) {  // FTDI vendor request
      vendor.push_back({type, req, value, index, length});
      if (req == 0x00 && value == 1) {  // purge RX: the chip drops what it holds for the host
        tx.clear();
      }
      return;
    }
    if (type == 0xc0 && req == 0x0a) return give({16});            // latency timer
    if (type == 0xc0 && req == 0x05) return give({kStatus0, kStatus1});  // modem status
    urb->status = -EPIPE;
  }

  // Returns errno (0 = success).
  int submit(UMockdevIoctlData* arg) {
    GError* e = nullptr;
    UMockdevIoctlData* urbd = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_urb), &e);
    if (!urbd) {
      if (e) g_error_free(e);
      return EFAULT;
    }
    auto* urb = reinterpret_cast<usbdevfs_urb*>(urbd->data);
    if (urb->buffer_length > 0) {
      UMockdevIoctlData* bufd = umockdev_ioctl_data_resolve(urbd, offsetof(usbdevfs_urb, buffer),
                                                            static_cast<gsize>(urb->buffer_length), &e);
      if (!bufd) {
        if (e) g_error_free(e);
        g_object_unref(urbd);
        return EFAULT;
      }
      g_object_unref(bufd);  // urbd keeps it
    }
    if (unplugged) {
      g_object_unref(urbd);
      return ENODEV;
    }
    Urb u{urbd};  // the reference resolve() returned
    auto* buf = static_cast<std::uint8_t*>(urb->buffer);
    if (urb->type == USBDEVFS_URB_TYPE_CONTROL) {
      control(urb, buf);
      done.push_back(u);
    } else if (urb->type == USBDEVFS_URB_TYPE_BULK && urb->endpoint == 0x02) {
      consume_out(buf, static_cast<std::size_t>(urb->buffer_length));
      urb->actual_length = urb->buffer_length;
      urb->status = 0;
      done.push_back(u);
      serve_pending();
    } else if (urb->type == USBDEVFS_URB_TYPE_BULK && urb->endpoint == 0x81) {
      advance_motion();
      if (!tx.empty() || b.idle_status_packets) {
        fill_in(u);
        done.push_back(u);
      } else {
        pending_in.push_back(u);
      }
    } else {
      g_object_unref(u.data);
      return EINVAL;
    }
    return 0;
  }

  void unplug_now() {
    unplugged = true;
    for (Urb& u : pending_in) {
      u.urb()->status = -ESHUTDOWN;
      u.urb()->actual_length = 0;
      done.push_back(u);
    }
    pending_in.clear();
  }

  // The handle-ioctl signal, on the testbed's handler thread.
  gboolean on_ioctl(UMockdevIoctlClient* client) {
    std::lock_guard lock(mutex);
    const gulong request = umockdev_ioctl_client_get_request(client);
    UMockdevIoctlData* arg = umockdev_ioctl_client_get_arg(client);
    GError* e = nullptr;
    auto finish = [&](int err) {
      umockdev_ioctl_client_complete(client, err ? -1 : 0, err);
      return TRUE;
    };
    if (unplugged && done.empty() && request != USBDEVFS_RELEASEINTERFACE) return finish(ENODEV);
    switch (request) {
      case USBDEVFS_SUBMITURB:
        return finish(submit(arg));
      case USBDEVFS_REAPURB:
      case USBDEVFS_REAPURBNDELAY: {
        if (done.empty()) return finish(EAGAIN);
        UMockdevIoctlData* pp = umockdev_ioctl_data_resolve(arg, 0, sizeof(void*), &e);
        if (!pp) return finish(EFAULT);
        Urb u = done.front();
        done.pop_front();
        umockdev_ioctl_data_set_ptr(pp, 0, u.data);
        g_object_unref(u.data);  // pp holds it now
        g_object_unref(pp);
        return finish(0);
      }
      case USBDEVFS_DISCARDURB: {
        const gulong addr = *reinterpret_cast<gulong*>(arg->data);
        for (auto it = pending_in.begin(); it != pending_in.end(); ++it) {
          if (it->data->client_addr == addr) {
            it->urb()->status = -ENOENT;
            it->urb()->actual_length = 0;
            done.push_back(*it);
            pending_in.erase(it);
            return finish(0);
          }
        }
        return finish(EINVAL);
      }
      case USBDEVFS_CLAIMINTERFACE:
        if (driver_bound) return finish(EBUSY);
        claimed = true;
        return finish(0);
      case USBDEVFS_RELEASEINTERFACE:
        claimed = false;
        return finish(0);
      case USBDEVFS_GETDRIVER: {
        UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_getdriver), &e);
        if (!d) return finish(EFAULT);
        auto* gd = reinterpret_cast<usbdevfs_getdriver*>(d->data);
        g_object_unref(d);  // the argument keeps it until completion
        if (!driver_bound) return finish(ENODATA);
        std::snprintf(gd->driver, sizeof gd->driver, "ftdi_sio");
        return finish(0);
      }
      case USBDEVFS_IOCTL: {
        UMockdevIoctlData* d = umockdev_ioctl_data_resolve(arg, 0, sizeof(usbdevfs_ioctl), &e);
        if (!d) return finish(EFAULT);
        const auto* io = reinterpret_cast<usbdevfs_ioctl*>(d->data);
        g_object_unref(d);
        if (io->ioctl_code == static_cast<int>(USBDEVFS_DISCONNECT)) {
          if (!driver_bound) return finish(ENODATA);
          driver_bound = false;
          return finish(0);
        }
        if (io->ioctl_code == static_cast<int>(USBDEVFS_CONNECT)) {
          driver_bound = true;
          return finish(0);
        }
        return finish(ENOTTY);
      }
      case USBDEVFS_SETCONFIGURATION:
      case USBDEVFS_SETINTERFACE:
      case USBDEVFS_CLEAR_HALT:
      case USBDEVFS_RESET:
        return finish(0);
      default:
        return finish(ENOTTY);
    }
  }
};

namespace {
gboolean handle_ioctl_cb(UMockdevIoctlBase*, UMockdevIoctlClient* client, gpointer user) {
  return static_cast<FtdiAptDevice::State*>(user)->on_ioctl(client);
}
}  // namespace

FtdiAptDevice::FtdiAptDevice(UsbTestbed& testbed, int devnum, AptModelBehaviour behaviour)
    : state_(std::make_unique<State>()), testbed_(testbed) {
  state_->b = behaviour;
  state_->driver_bound = behaviour.kernel_driver_bound;
  devnode_ = fmt::format("/dev/bus/usb/001/{:03d}", devnum);
  const std::string sys = fmt::format("/devices/pci0000:00/0000:00:14.0/usb1/1-{}", devnum);
  const std::string text = fmt::format(
      "P: {sys}\n"
      "N: bus/usb/001/{n:03d}={d}\n"
      "E: SUBSYSTEM=usb\nE: DEVTYPE=usb_device\nE: DEVNAME={node}\n"
      "E: BUSNUM=001\nE: DEVNUM={n:03d}\nE: ID_VENDOR_ID=0403\nE: ID_MODEL_ID=faf0\n"
      "A: busnum=1\nA: devnum={n}\nA: idVendor=0403\nA: idProduct=faf0\nA: speed=12\n"
      "A: bConfigurationValue=1\nA: bNumInterfaces= 1\nA: serial={serial}\nA: dev=189:{minor}\n"
      "H: descriptors={d}\n",
      fmt::arg("sys", sys), fmt::arg("n", devnum), fmt::arg("d", kDescriptors), fmt::arg("node", devnode_),
      fmt::arg("serial", behaviour.serial), fmt::arg("minor", devnum - 1));
  GError* e = nullptr;
  UsbTestbed::Impl& tb = testbed.impl();
  if (!umockdev_testbed_add_from_string(tb.testbed, text.c_str(), &e)) {
    const std::string why = e ? e->message : "unknown";
    if (e) g_error_free(e);
    throw std::runtime_error("umockdev add_from_string: " + why);
  }
  state_->handler = umockdev_ioctl_base_new();
  g_signal_connect(state_->handler, "handle-ioctl", G_CALLBACK(handle_ioctl_cb), state_.get());
  if (!umockdev_testbed_attach_ioctl(tb.testbed, devnode_.c_str(), state_->handler, &e)) {
    const std::string why = e ? e->message : "unknown";
    if (e) g_error_free(e);
    throw std::runtime_error("umockdev attach_ioctl: " + why);
  }
}

FtdiAptDevice::~FtdiAptDevice() {
  GError* e = nullptr;
  umockdev_testbed_detach_ioctl(testbed_.impl().testbed, devnode_.c_str(), &e);
  if (e) g_error_free(e);
  {
    std::lock_guard lock(state_->mutex);
    for (Urb& u : state_->pending_in) g_object_unref(u.data);
    for (Urb& u : state_->done) g_object_unref(u.data);
    state_->pending_in.clear();
    state_->done.clear();
  }
  g_signal_handlers_disconnect_by_data(state_->handler, state_.get());
  g_object_unref(state_->handler);
}

void FtdiAptDevice::unplug() {
  std::lock_guard lock(state_->mutex);
  state_->unplug_now();
}

std::vector<ControlRecord> FtdiAptDevice::vendor_requests() const {
  std::lock_guard lock(state_->mutex);
  return state_->vendor;
}
std::vector<std::uint16_t> FtdiAptDevice::apt_commands() const {
  std::lock_guard lock(state_->mutex);
  return state_->commands;
}
std::vector<std::int32_t> FtdiAptDevice::move_targets() const {
  std::lock_guard lock(state_->mutex);
  return state_->targets;
}
bool FtdiAptDevice::kernel_driver_bound() const {
  std::lock_guard lock(state_->mutex);
  return state_->driver_bound;
}
bool FtdiAptDevice::claimed() const {
  std::lock_guard lock(state_->mutex);
  return state_->claimed;
}
int FtdiAptDevice::identify_count() const {
  std::lock_guard lock(state_->mutex);
  return state_->identifies;
}
std::int32_t FtdiAptDevice::position_counts() const {
  std::lock_guard lock(state_->mutex);
  return state_->position;
}
void FtdiAptDevice::set_position_counts(std::int32_t counts) {
  std::lock_guard lock(state_->mutex);
  state_->position = counts;
}

}  // namespace pinhole::test
