#include "app/x11_keys.h"

#include <X11/Xlib.h>
#include <X11/Xutil.h>

#include <cstring>

namespace anicoat::test {
namespace {

Window findWindow(Display* d, Window w, const std::string& prefix) {
    char* name = nullptr;
    if (XFetchName(d, w, &name) && name) {
        const bool match = std::strncmp(name, prefix.c_str(), prefix.size()) == 0;
        XFree(name);
        if (match) return w;
    }
    Window root = 0, parent = 0, *children = nullptr;
    unsigned n = 0;
    Window found = 0;
    if (XQueryTree(d, w, &root, &parent, &children, &n)) {
        for (unsigned i = 0; i < n && !found; ++i) found = findWindow(d, children[i], prefix);
        if (children) XFree(children);
    }
    return found;
}

}  // namespace

bool sendKeyTap(const std::string& display, const std::string& titlePrefix, const std::string& key, bool ctrl,
                bool shift) {
    Display* d = XOpenDisplay(display.c_str());
    if (!d) return false;
    const Window w = findWindow(d, DefaultRootWindow(d), titlePrefix);
    const KeySym sym = XStringToKeysym(key.c_str());
    const KeyCode code = sym == NoSymbol ? 0 : XKeysymToKeycode(d, sym);
    if (!w || !code) {
        XCloseDisplay(d);
        return false;
    }
    XKeyEvent e{};
    e.display = d;
    e.window = w;
    e.root = DefaultRootWindow(d);
    e.subwindow = 0;
    e.time = CurrentTime;
    e.x = e.y = e.x_root = e.y_root = 1;
    e.same_screen = True;
    e.keycode = code;
    e.state = (ctrl ? ControlMask : 0u) | (shift ? ShiftMask : 0u);
    e.type = KeyPress;
    XSendEvent(d, w, True, KeyPressMask, reinterpret_cast<XEvent*>(&e));
    e.type = KeyRelease;
    XSendEvent(d, w, True, KeyReleaseMask, reinterpret_cast<XEvent*>(&e));
    XFlush(d);  // both in one flush: they reach the viewer within one event poll
    XCloseDisplay(d);
    return true;
}

bool movePointer(const std::string& display, const std::string& titlePrefix, int x, int y) {
    Display* d = XOpenDisplay(display.c_str());
    if (!d) return false;
    const Window w = findWindow(d, DefaultRootWindow(d), titlePrefix);
    if (!w) {
        XCloseDisplay(d);
        return false;
    }
    XSetInputFocus(d, w, RevertToPointerRoot, CurrentTime);
    XWarpPointer(d, 0, w, 0, 0, 0, 0, x, y);
    XFlush(d);
    XCloseDisplay(d);
    return true;
}

bool sendModifier(const std::string& display, const std::string& titlePrefix, const std::string& key, bool press) {
    Display* d = XOpenDisplay(display.c_str());
    if (!d) return false;
    const Window w = findWindow(d, DefaultRootWindow(d), titlePrefix);
    const KeySym sym = XStringToKeysym(key.c_str());
    const KeyCode code = sym == NoSymbol ? 0 : XKeysymToKeycode(d, sym);
    if (!w || !code) {
        XCloseDisplay(d);
        return false;
    }
    XKeyEvent e{};
    e.display = d;
    e.window = w;
    e.root = DefaultRootWindow(d);
    e.time = CurrentTime;
    e.x = e.y = e.x_root = e.y_root = 1;
    e.same_screen = True;
    e.keycode = code;
    e.state = press ? 0u : ControlMask;
    e.type = press ? KeyPress : KeyRelease;
    XSendEvent(d, w, True, press ? KeyPressMask : KeyReleaseMask, reinterpret_cast<XEvent*>(&e));
    XFlush(d);
    XCloseDisplay(d);
    return true;
}

bool sendLeftButton(const std::string& display, const std::string& titlePrefix, int x, int y, bool press, bool ctrl) {
    Display* d = XOpenDisplay(display.c_str());
    if (!d) return false;
    const Window w = findWindow(d, DefaultRootWindow(d), titlePrefix);
    if (!w) {
        XCloseDisplay(d);
        return false;
    }
    XButtonEvent e{};
    e.display = d;
    e.window = w;
    e.root = DefaultRootWindow(d);
    e.time = CurrentTime;
    e.x = x;
    e.y = y;
    e.x_root = x;
    e.y_root = y;
    e.same_screen = True;
    e.button = Button1;
    e.state = (ctrl ? ControlMask : 0u) | (press ? 0u : Button1Mask);
    e.type = press ? ButtonPress : ButtonRelease;
    XSendEvent(d, w, True, press ? ButtonPressMask : ButtonReleaseMask, reinterpret_cast<XEvent*>(&e));
    XFlush(d);
    XCloseDisplay(d);
    return true;
}

}  // namespace anicoat::test
