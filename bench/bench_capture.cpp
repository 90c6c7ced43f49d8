// Capture planning and the instrument link. Planning + ordering of the paper's two slices is
// compared with planning the same acquisitions in raster order (kinematics and merging only);
// a protocol round trip to the simulator is compared with a bare echo over a pseudo-terminal.
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "anicoat/device/instrument_client.h"
#include "anicoat/device/plan.h"
#include "anicoat/device/simulator.h"
#include "bench_util.h"

using namespace anicoat;
using namespace anicoat::device;

int main() {
    const InstrumentSpec spec = defaultInstrument();
    const AngularGrid grid = AngularGrid::paperDefault();

    PlanOptions ordered, raster;
    raster.optimiseOrder = false;
    PhasePlan p1, p2, r1, r2;
    const double planMs = bench::medianMs(5, [&] {
        p1 = planAnisotropicPhase(spec, grid, spec.home(), ordered);
        p2 = planCharacteristicPhase(spec, grid, 5, p1, ordered);
    });
    const double floorMs = bench::medianMs(5, [&] {
        r1 = planAnisotropicPhase(spec, grid, spec.home(), raster);
        r2 = planCharacteristicPhase(spec, grid, 5, r1, raster);
    });
    bench::report("plan+order paper grid (432+72 acq.)", planMs, "raster plan (IK + merge)", floorMs);
    const double om = p1.motionS + p2.motionS, rm = r1.motionS + r2.motionS;
    std::printf("estimated motion: ordered %.0f s, raster %.0f s, ratio %.3f; with exposures %.0f s vs %.0f s\n", om,
                rm, om / rm, om + p1.exposureS + p2.exposureS, rm + r1.exposureS + r2.exposureS);

    // Nearest neighbour alone (no improvement budget) against NN + 2-opt + or-opt.
    std::vector<AxisPositions> pts;
    for (const auto& a : r1.acquisitions) pts.push_back(a.geometry.axes);
    const auto nn = orderForMotion(spec, spec.home(), pts, 0.0);
    std::vector<AxisPositions> nnPts;
    for (auto k : nn) nnPts.push_back(pts[k]);
    std::printf("phase 1 motion: raster %.0f s, nearest neighbour (+ first 2-opt sweep) %.0f s, full ordering %.0f s\n",
                r1.motionS, pathMotionS(spec, spec.home(), nnPts), p1.motionS);

    // Link: STATUS round trips through the simulator versus a bare pty echo of a line as long.
    SimOptions so;
    so.spec = spec;
    so.timeScale = 0.001;
    Simulator sim(so);
    sim.start();
    ClientOptions co;
    co.timeScale = so.timeScale;
    InstrumentClient client(openSerialTransport(sim.portPath(), spec.baud), spec, co);
    const int n = 200;
    const double linkMs = bench::medianMs(5,
                                          [&] {
                                              for (int k = 0; k < n; ++k) client.status();
                                          }) /
                          n;

    const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
    ::grantpt(master);
    ::unlockpt(master);
    const int slave = ::open(::ptsname(master), O_RDWR | O_NOCTTY);
    termios t{};
    ::tcgetattr(slave, &t);
    ::cfmakeraw(&t);
    ::tcsetattr(slave, TCSANOW, &t);
    std::atomic<bool> stop{false};
    std::thread echo([&] {
        char buf[256];
        while (!stop) {
            pollfd p{master, POLLIN, 0};
            if (::poll(&p, 1, 20) > 0) {
                const ssize_t r = ::read(master, buf, sizeof buf);
                if (r > 0 && ::write(master, buf, static_cast<std::size_t>(r)) < 0) break;
            }
        }
    });
    const std::string line = encodeLine({1, "STATUS", {}});
    const double echoMs = bench::medianMs(5,
                                          [&] {
                                              char buf[256];
                                              for (int k = 0; k < n; ++k) {
                                                  if (::write(slave, line.data(), line.size()) < 0) std::abort();
                                                  std::size_t got = 0;
                                                  while (got < line.size()) {
                                                      const ssize_t r = ::read(slave, buf, sizeof buf);
                                                      if (r <= 0) std::abort();
                                                      got += static_cast<std::size_t>(r);
                                                  }
                                              }
                                          }) /
                          n;
    stop = true;
    echo.join();
    ::close(slave);
    ::close(master);
    bench::report("protocol round trip (STATUS, simulator)", linkMs, "bare pty echo of a line", echoMs);
    sim.stop();
    return 0;
}
