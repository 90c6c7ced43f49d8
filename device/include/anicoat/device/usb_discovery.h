// USB devices that match the instrument's configured vendor/product ids. usb_discovery.cpp is the
// only file that includes libusb.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace anicoat::device {

struct UsbDeviceInfo {
    int bus = 0;
    int address = 0;
    std::uint16_t vendorId = 0, productId = 0;
};

struct UsbScan {
    bool available = false;  // libusb could enumerate the bus
    std::string note;        // why not, when it could not (no /dev/bus/usb in a container, ...)
    std::vector<UsbDeviceInfo> matches;
    std::size_t deviceCount = 0;
};

// Enumerates the USB bus and keeps the devices with the given ids. Never throws for an absent
// or inaccessible bus: that is reported in `note`.
UsbScan findUsbDevices(std::uint16_t vendorId, std::uint16_t productId);

}  // namespace anicoat::device
