#include "anicoat/core/framework/render_mode.h"

#include <deque>
#include <limits>
#include <mutex>

#include "anicoat/core/util/error.h"

namespace anicoat {

namespace {

// A row and the words it owns (a registered spec's views may point anywhere; the row's point
// here). A deque: rows never move, so references to them stay valid as modes are added.
struct Row {
    std::string name, alias;
    RenderModeSpec spec;
};

// The known modes: the builtin rows, then those registered at run time.
struct Registry {
    std::mutex mutex;
    std::deque<Row> rows;
    Registry() {
        for (const RenderModeSpec& s : builtinRenderModes()) add(s);
    }
    Row& add(const RenderModeSpec& spec) {
        Row& row = rows.emplace_back(Row{std::string(spec.name), std::string(spec.alias), spec});
        row.spec.name = row.name;
        row.spec.alias = row.alias;
        return row;
    }
};

Registry& registry() {
    static Registry r;
    return r;
}

bool names(const RenderModeSpec& m, std::string_view word) {
    return !word.empty() && (word == m.name || (!m.alias.empty() && word == m.alias));
}

const RenderModeSpec* find(RenderMode mode) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    return mode.id() < r.rows.size() ? &r.rows[mode.id()].spec : nullptr;
}

}  // namespace

RenderMode registerRenderMode(const RenderModeSpec& spec) {
    const std::string name(spec.name);
    if (name.empty()) throw ValueError("render mode: the name must not be empty");
    if (!spec.table) throw ValueError("render mode '" + name + "': no table builder");
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    for (const Row& row : r.rows)
        for (std::string_view word : {spec.name, spec.alias})
            if (names(row.spec, word))
                throw ValueError("render mode '" + name + "': the word '" + std::string(word) +
                                 "' is already render mode " + row.name);
    if (r.rows.size() > std::numeric_limits<std::uint16_t>::max())
        throw ValueError("render mode '" + name + "': too many render modes");
    Row& row = r.add(spec);
    row.spec.mode = RenderMode(static_cast<std::uint16_t>(r.rows.size() - 1));
    return row.spec.mode;
}

std::vector<RenderModeSpec> renderModes() {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    std::vector<RenderModeSpec> out;
    out.reserve(r.rows.size());
    for (const Row& row : r.rows) out.push_back(row.spec);
    return out;
}

const RenderModeSpec& renderModeSpec(RenderMode mode) {
    const RenderModeSpec* m = find(mode);
    if (!m) throw ValueError("unknown render mode");
    return *m;
}

const char* renderModeName(RenderMode mode) {
    const RenderModeSpec* m = find(mode);
    return m ? m->name.data() : "?";  // the rows' words are std::strings, NUL-terminated
}

RenderMode parseRenderMode(const std::string& name) {
    for (const RenderModeSpec& m : renderModes())
        if (names(m, name)) return m.mode;
    throw ValueError("unknown render mode '" + name + "' (" + renderModeNames() + ")");
}

std::string renderModeNames(bool reconstructOnly) {
    std::string out;
    for (const RenderModeSpec& m : renderModes())
        if (!reconstructOnly || m.reconstructs()) out += (out.empty() ? "" : ", ") + std::string(m.name);
    return out;
}

}  // namespace anicoat
