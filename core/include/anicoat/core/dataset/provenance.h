// Where a coating came from (manifest field "provenance"): a free-form JSON object that each
// producer (capture, import, synthesis, reconstruction, transfer) adds its record to. Held behind
// a pointer so that this header, and every header that includes coating.h, needs only
// nlohmann/json_fwd.hpp; code that reads or writes the records includes nlohmann/json.hpp.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace anicoat {

class Provenance {
public:
    Provenance();  // an empty object
    Provenance(const Provenance& other);
    Provenance(Provenance&& other) noexcept;
    Provenance& operator=(const Provenance& other);
    Provenance& operator=(Provenance&& other) noexcept;
    Provenance& operator=(const nlohmann::json& records);  // replaces all records
    ~Provenance();

    nlohmann::json& json();
    const nlohmann::json& json() const;
    // The record under `key` (created empty when missing), as nlohmann::json::operator[].
    nlohmann::json& operator[](const std::string& key);
    // The record under `key`; throws nlohmann::json::out_of_range when missing (like at()).
    const nlohmann::json& operator[](const std::string& key) const;
    // The record under `key`; throws nlohmann::json::out_of_range when missing.
    const nlohmann::json& at(const std::string& key) const;

    bool operator==(const Provenance& other) const;

private:
    std::unique_ptr<nlohmann::json> m_json;  // never null
};

}  // namespace anicoat
