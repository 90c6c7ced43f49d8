#include "anicoat/core/dataset/provenance.h"

#include <nlohmann/json.hpp>

namespace anicoat {

Provenance::Provenance() : m_json(std::make_unique<nlohmann::json>(nlohmann::json::object())) {}
Provenance::Provenance(const Provenance& other) : m_json(std::make_unique<nlohmann::json>(*other.m_json)) {}
// A moved-from provenance stays a valid empty object (m_json is never null).
Provenance::Provenance(Provenance&& other) noexcept
    : m_json(std::make_unique<nlohmann::json>(std::move(*other.m_json))) {
    *other.m_json = nlohmann::json::object();
}
Provenance& Provenance::operator=(const Provenance& other) {
    if (this != &other) *m_json = *other.m_json;
    return *this;
}
Provenance& Provenance::operator=(Provenance&& other) noexcept {
    if (this != &other) {
        *m_json = std::move(*other.m_json);
        *other.m_json = nlohmann::json::object();
    }
    return *this;
}
Provenance& Provenance::operator=(const nlohmann::json& records) {
    *m_json = records;
    return *this;
}
Provenance::~Provenance() = default;

nlohmann::json& Provenance::json() { return *m_json; }
const nlohmann::json& Provenance::json() const { return *m_json; }
nlohmann::json& Provenance::operator[](const std::string& key) { return (*m_json)[key]; }
const nlohmann::json& Provenance::operator[](const std::string& key) const { return m_json->at(key); }
const nlohmann::json& Provenance::at(const std::string& key) const { return m_json->at(key); }
bool Provenance::operator==(const Provenance& other) const { return *m_json == *other.m_json; }

}  // namespace anicoat
