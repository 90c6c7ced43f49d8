// The libusb adapter (the only file that includes libusb.h).
#include "anicoat/device/usb_discovery.h"

#include <libusb.h>

namespace anicoat::device {

UsbScan findUsbDevices(std::uint16_t vendorId, std::uint16_t productId) {
    UsbScan scan;
    libusb_context* ctx = nullptr;
    const int rc = libusb_init(&ctx);
    if (rc != LIBUSB_SUCCESS) {
        scan.note = std::string("libusb could not start: ") + libusb_strerror(static_cast<libusb_error>(rc));
        return scan;
    }
    libusb_device** list = nullptr;
    const ssize_t n = libusb_get_device_list(ctx, &list);
    if (n < 0) {
        scan.note = std::string("libusb could not list devices: ") + libusb_strerror(static_cast<libusb_error>(n));
        libusb_exit(ctx);
        return scan;
    }
    scan.available = true;
    scan.deviceCount = static_cast<std::size_t>(n);
    for (ssize_t k = 0; k < n; ++k) {
        libusb_device_descriptor d{};
        if (libusb_get_device_descriptor(list[k], &d) != LIBUSB_SUCCESS) continue;
        if (d.idVendor == vendorId && d.idProduct == productId)
            scan.matches.push_back(
                {libusb_get_bus_number(list[k]), libusb_get_device_address(list[k]), d.idVendor, d.idProduct});
    }
    libusb_free_device_list(list, 1);
    libusb_exit(ctx);
    return scan;
}

}  // namespace anicoat::device
