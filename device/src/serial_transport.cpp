// The libserialport adapter (the only file that includes libserialport.h).
#include "anicoat/device/serial_transport.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <libserialport.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "anicoat/core/util/error.h"
#include "anicoat/device/protocol.h"

namespace anicoat::device {

namespace {

using Clock = std::chrono::steady_clock;

std::string spError(const std::string& what, const std::string& port) {
    const char* m = sp_last_error_message();
    std::string s = "serial port " + port + ": " + what + ": " + (m ? m : "unknown error");
    if (m) sp_free_error_message(const_cast<char*>(m));
    return s;
}

// Shared line buffering over a "read what is there within t ms" primitive.
class BufferedLineTransport : public LineTransport {
public:
    explicit BufferedLineTransport(std::string name) : m_name(std::move(name)) {}

    std::optional<std::string> readLine(std::chrono::milliseconds timeout) override {
        const auto deadline = Clock::now() + timeout;
        for (;;) {
            if (auto l = m_lines.next()) return l;
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
            if (left <= 0) return std::nullopt;
            char buf[4096];
            const int n = readSome(buf, sizeof buf, static_cast<int>(left));
            if (n > 0) m_lines.feed(buf, static_cast<std::size_t>(n));
        }
    }

    void discardInput() override {
        char buf[4096];
        while (readSome(buf, sizeof buf, 0) > 0) {}
        while (m_lines.next()) {}
        m_lines = LineAssembler{};
    }

    const std::string& portName() const override { return m_name; }

protected:
    // Bytes available within timeoutMs (0 = poll), 0 when none; throws DeviceError.
    virtual int readSome(char* buf, std::size_t n, int timeoutMs) = 0;
    std::string m_name;
    LineAssembler m_lines;
};

class LibSerialPortTransport final : public BufferedLineTransport {
public:
    LibSerialPortTransport(const std::string& name, sp_port* port) : BufferedLineTransport(name), m_port(port) {}
    ~LibSerialPortTransport() override {
        sp_close(m_port);
        sp_free_port(m_port);
    }
    void writeLine(const std::string& line) override {
        // 1 s: a line of at most 4 kB takes 0.36 s at 115200 baud.
        const sp_return r = sp_blocking_write(m_port, line.data(), line.size(), 1000);
        if (r < 0) throw DeviceError(spError("write failed", m_name));
        if (static_cast<std::size_t>(r) != line.size())
            throw DeviceError("serial port " + m_name + ": write timed out");
    }

protected:
    int readSome(char* buf, std::size_t n, int timeoutMs) override {
        const sp_return r = timeoutMs > 0 ? sp_blocking_read_next(m_port, buf, n, static_cast<unsigned>(timeoutMs))
                                          : sp_nonblocking_read(m_port, buf, n);
        if (r < 0) throw DeviceError(spError("read failed", m_name));
        return static_cast<int>(r);
    }

private:
    sp_port* m_port;
};

class TermiosTransport final : public BufferedLineTransport {
public:
    TermiosTransport(const std::string& name, int fd) : BufferedLineTransport(name), m_fd(fd) {}
    ~TermiosTransport() override { ::close(m_fd); }
    void writeLine(const std::string& line) override {
        std::size_t done = 0;
        while (done < line.size()) {
            const ssize_t w = ::write(m_fd, line.data() + done, line.size() - done);
            if (w < 0) {
                if (errno == EINTR) continue;
                if (errno == EAGAIN) {
                    pollfd p{m_fd, POLLOUT, 0};
                    if (::poll(&p, 1, 1000) <= 0) throw DeviceError("serial port " + m_name + ": write timed out");
                    continue;
                }
                throw DeviceError("serial port " + m_name + ": write failed: " + std::strerror(errno));
            }
            done += static_cast<std::size_t>(w);
        }
    }

protected:
    int readSome(char* buf, std::size_t n, int timeoutMs) override {
        pollfd p{m_fd, POLLIN, 0};
        const int pr = ::poll(&p, 1, timeoutMs);
        if (pr < 0) {
            if (errno == EINTR) return 0;
            throw DeviceError("serial port " + m_name + ": poll failed: " + std::strerror(errno));
        }
        if (pr == 0) return 0;
        if (p.revents & (POLLERR | POLLNVAL)) throw DeviceError("serial port " + m_name + ": device error");
        const ssize_t r = ::read(m_fd, buf, n);
        if (r < 0) {
            if (errno == EAGAIN || errno == EINTR) return 0;
            throw DeviceError("serial port " + m_name + ": read failed: " + std::strerror(errno));
        }
        if (r == 0 && (p.revents & POLLHUP)) {
            // The other side closed (simulator gone): report it rather than spin.
            throw DeviceError("serial port " + m_name + ": hung up");
        }
        return static_cast<int>(r);
    }

private:
    int m_fd;
};

speed_t termiosSpeed(int baud) {
    switch (baud) {
        case 9600: return B9600;
        case 19200: return B19200;
        case 38400: return B38400;
        case 57600: return B57600;
        case 115200: return B115200;
        case 230400: return B230400;
        case 460800: return B460800;
        case 921600: return B921600;
        default: return B0;
    }
}

// One program per port: flock (honoured by every anicoat-capture, also as root) and TIOCEXCL
// (the kernel refuses further opens of the terminal to non-root programs). Throws DeviceError
// naming the port when another program holds it.
void lockPort(int fd, const std::string& port) {
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno == EWOULDBLOCK)
            throw DeviceError("serial port " + port +
                              ": in use by another program (locked); only one capture per port");
        throw DeviceError("serial port " + port + ": cannot lock: " + std::strerror(errno));
    }
    ::ioctl(fd, TIOCEXCL);  // best effort: not every driver supports it
}

// "not found" only for a path that does not exist: a folder or a regular file is named as what
// it is (a character device that is no serial port, such as /dev/null, is named when opening it
// fails; the port is not opened twice, which resets some USB instruments).
void checkPortPath(const std::string& port) {
    struct stat st {};
    if (::stat(port.c_str(), &st) != 0) {
        if (errno == ENOENT) throw DeviceError("serial port " + port + ": not found (no such device)");
        throw DeviceError("serial port " + port + ": cannot be examined: " + std::strerror(errno));
    }
    if (S_ISDIR(st.st_mode)) throw DeviceError("serial port " + port + ": is a folder, not a serial port");
    if (!S_ISCHR(st.st_mode)) throw DeviceError("serial port " + port + ": is a regular file, not a serial port");
}

bool isPseudoTerminal(const std::string& port) {
    std::error_code ec;
    const auto real = std::filesystem::canonical(port, ec);
    return !ec && real.string().rfind("/dev/pts/", 0) == 0;
}

std::unique_ptr<LineTransport> openTermios(const std::string& port, int baud) {
    const int fd = ::open(port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        if (errno == EBUSY) throw DeviceError("serial port " + port + ": in use by another program (busy)");
        throw DeviceError("serial port " + port + ": cannot open: " + std::strerror(errno));
    }
    try {
        lockPort(fd, port);
    } catch (...) {
        ::close(fd);
        throw;
    }
    termios t{};
    if (::tcgetattr(fd, &t) != 0) {
        ::close(fd);
        throw DeviceError("serial port " + port + ": not a terminal: " + std::strerror(errno));
    }
    ::cfmakeraw(&t);
    const speed_t sp = termiosSpeed(baud);
    if (sp == B0) {
        ::close(fd);
        throw DeviceError("serial port " + port + ": unsupported baud rate " + std::to_string(baud));
    }
    ::cfsetispeed(&t, sp);
    ::cfsetospeed(&t, sp);
    t.c_cflag |= CLOCAL | CREAD;
    if (::tcsetattr(fd, TCSANOW, &t) != 0) {
        ::close(fd);
        throw DeviceError("serial port " + port + ": cannot configure: " + std::strerror(errno));
    }
    ::tcflush(fd, TCIFLUSH);
    return std::make_unique<TermiosTransport>(port, fd);
}

}  // namespace

std::unique_ptr<LineTransport> openSerialTransport(const std::string& port, int baud) {
    if (port.empty()) throw DeviceError("serial port: no port name given");
    checkPortPath(port);
    if (isPseudoTerminal(port)) return openTermios(port, baud);
    sp_port* p = nullptr;
    if (sp_get_port_by_name(port.c_str(), &p) != SP_OK)
        throw DeviceError("serial port " + port + ": is a device but not a serial port");
    if (sp_open(p, SP_MODE_READ_WRITE) != SP_OK) {
        const std::string e = spError("cannot open", port);
        sp_free_port(p);
        throw DeviceError(e);
    }
    {
        int fd = -1;
        if (sp_get_port_handle(p, &fd) == SP_OK && fd >= 0) {
            try {
                lockPort(fd, port);
            } catch (...) {
                sp_close(p);
                sp_free_port(p);
                throw;
            }
        }
    }
    const bool ok = sp_set_baudrate(p, baud) == SP_OK && sp_set_bits(p, 8) == SP_OK &&
                    sp_set_parity(p, SP_PARITY_NONE) == SP_OK && sp_set_stopbits(p, 1) == SP_OK &&
                    sp_set_flowcontrol(p, SP_FLOWCONTROL_NONE) == SP_OK;
    if (!ok) {
        const std::string e = spError("cannot configure 8N1 at " + std::to_string(baud) + " baud", port);
        sp_close(p);
        sp_free_port(p);
        throw DeviceError(e);
    }
    sp_flush(p, SP_BUF_INPUT);
    return std::make_unique<LibSerialPortTransport>(port, p);
}

std::vector<SerialPortInfo> listSerialPorts() {
    sp_port** list = nullptr;
    if (sp_list_ports(&list) != SP_OK) throw DeviceError(spError("cannot enumerate", "(all)"));
    std::vector<SerialPortInfo> out;
    for (sp_port** it = list; *it; ++it) {
        SerialPortInfo info;
        auto str = [](const char* s) { return std::string(s ? s : ""); };
        info.name = str(sp_get_port_name(*it));
        info.description = str(sp_get_port_description(*it));
        switch (sp_get_port_transport(*it)) {
            case SP_TRANSPORT_USB: info.transport = "usb"; break;
            case SP_TRANSPORT_BLUETOOTH: info.transport = "bluetooth"; break;
            default: info.transport = "native"; break;
        }
        int vid = 0, pid = 0;
        if (sp_get_port_transport(*it) == SP_TRANSPORT_USB && sp_get_port_usb_vid_pid(*it, &vid, &pid) == SP_OK) {
            info.hasUsbIds = true;
            info.vendorId = static_cast<std::uint16_t>(vid);
            info.productId = static_cast<std::uint16_t>(pid);
            info.manufacturer = str(sp_get_port_usb_manufacturer(*it));
            info.product = str(sp_get_port_usb_product(*it));
            info.serial = str(sp_get_port_usb_serial(*it));
        }
        out.push_back(std::move(info));
    }
    sp_free_port_list(list);
    return out;
}

}  // namespace anicoat::device
