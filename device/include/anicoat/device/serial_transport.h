// Line transport to the instrument over a serial port. serial_transport.cpp is the only file
// that includes libserialport.h; its failures become DeviceError naming the port.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace anicoat::device {

// A bidirectional line channel: the client's view of the instrument.
class LineTransport {
public:
    virtual ~LineTransport() = default;
    // Writes one complete line (with its '\n'); throws DeviceError.
    virtual void writeLine(const std::string& line) = 0;
    // The next complete line (without '\n') within `timeout`, or nullopt.
    virtual std::optional<std::string> readLine(std::chrono::milliseconds timeout) = 0;
    // Discards input already received.
    virtual void discardInput() = 0;
    virtual const std::string& portName() const = 0;
};

// Opens a serial port at `baud`, 8N1, no flow control. Real ports go through libserialport.
// Pseudo-terminals (the simulator) go through termios directly: libserialport 0.1.1 looks every
// port up in /sys/class/tty and requires the modem-line ioctl TIOCMGET, neither of which a pty
// has, so it refuses to open one.
std::unique_ptr<LineTransport> openSerialTransport(const std::string& port, int baud);

struct SerialPortInfo {
    std::string name;  // e.g. /dev/ttyUSB0
    std::string description;
    std::string transport;  // "native", "usb", "bluetooth"
    bool hasUsbIds = false;
    std::uint16_t vendorId = 0, productId = 0;
    std::string manufacturer, product, serial;
};

// Every serial port libserialport enumerates; throws DeviceError when enumeration fails.
std::vector<SerialPortInfo> listSerialPorts();

}  // namespace anicoat::device
