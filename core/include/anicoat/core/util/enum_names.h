// One table per enum of the names it has in files, on the command line and in messages, and the
// two lookups every parser and writer needs (name -> value, value -> name). Declare the table once
// next to the enum's parser:
//   constexpr auto kToneCurves = enumNames<ToneCurve>("tone curve", {{ToneCurve::Clip, "clip"}, ...});
//   kToneCurves.name(ToneCurve::Aces) == "aces";  kToneCurves.parse("agx") == ToneCurve::Agx;
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "anicoat/core/util/error.h"

namespace anicoat {

template <class E>
struct EnumName {
    E value;
    std::string_view name;
};

template <class E, std::size_t N>
class EnumNames {
public:
    constexpr EnumNames(std::string_view what, const EnumName<E> (&entries)[N]) : m_what(what) {
        for (std::size_t i = 0; i < N; ++i) m_entries[i] = entries[i];
    }

    // What the enum is called in messages ("tone curve").
    constexpr std::string_view what() const { return m_what; }
    constexpr std::size_t size() const { return N; }
    constexpr const EnumName<E>* begin() const { return m_entries.data(); }
    constexpr const EnumName<E>* end() const { return m_entries.data() + N; }

    // The value's name; a value missing from the table is a bug in anicoat.
    constexpr std::string_view name(E value) const {
        for (const EnumName<E>& e : m_entries)
            if (e.value == value) return e.name;
        throw InvariantError(std::string(m_what) + ": value " + std::to_string(static_cast<long long>(value)) +
                             " has no name");
    }

    constexpr std::optional<E> find(std::string_view name) const {
        for (const EnumName<E>& e : m_entries)
            if (e.name == name) return e.value;
        return std::nullopt;
    }

    // The names in table order, joined: "clip, aces, agx".
    std::string list(std::string_view separator = ", ") const {
        std::string all;
        for (const EnumName<E>& e : m_entries) {
            if (!all.empty()) all += separator;
            all += e.name;
        }
        return all;
    }

    // The value named `name`; otherwise a ValueError "<what> '<name>' is not one of <list>".
    E parse(std::string_view name) const {
        if (const std::optional<E> v = find(name)) return *v;
        throw ValueError(std::string(m_what) + " '" + std::string(name) + "' is not one of " + list());
    }

    // Every value and every name appears once (check with a static_assert next to the table).
    constexpr bool unique() const {
        for (std::size_t i = 0; i < N; ++i)
            for (std::size_t k = i + 1; k < N; ++k)
                if (m_entries[i].value == m_entries[k].value || m_entries[i].name == m_entries[k].name) return false;
        return true;
    }

private:
    std::string_view m_what;
    std::array<EnumName<E>, N> m_entries{};
};

// The table for E; N is the number of entries.
template <class E, std::size_t N>
constexpr EnumNames<E, N> enumNames(std::string_view what, const EnumName<E> (&entries)[N]) {
    return EnumNames<E, N>(what, entries);
}

}  // namespace anicoat
