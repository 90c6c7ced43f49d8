// Sends key events to a window of an X display straight through Xlib (XSendEvent), press and
// release back to back: the fastest tap a user or a remote desktop can produce. Kept in its own
// file so that Xlib's macros (None, Status, Bool) stay out of the tests.
#pragma once

#include <string>

namespace anicoat::test {

// Presses and releases `key` (an X keysym name: "z", "F1", "space") with Control and/or Shift
// held (in the event's state) on the first top-level window whose name starts with
// `titlePrefix`. False when the display or the window is not found.
bool sendKeyTap(const std::string& display, const std::string& titlePrefix, const std::string& key, bool ctrl,
                bool shift);

// Gives that window the keyboard focus (there is no window manager under Xvfb) and moves the
// pointer to (x, y) of it, as a user's hover. False when the display or window is not found.
bool movePointer(const std::string& display, const std::string& titlePrefix, int x, int y);

// Presses or releases a modifier key ("Control_L", "Shift_L") on that window, leaving it held
// after a press (a ctrl+drag is a press, button events, a release).
bool sendModifier(const std::string& display, const std::string& titlePrefix, const std::string& key, bool press);

// Presses or releases the left mouse button at (x, y) of that window (move the pointer there
// first with movePointer), with Control in the event's state when `ctrl`.
bool sendLeftButton(const std::string& display, const std::string& titlePrefix, int x, int y, bool press, bool ctrl);

}  // namespace anicoat::test
