#include "anicoat/device/protocol.h"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "anicoat/core/util/error.h"

namespace anicoat::device {

const char* ParseResult::what() const {
    switch (status) {
        case ParseStatus::Ok: return "ok";
        case ParseStatus::Empty: return "empty line";
        case ParseStatus::TooLong: return "line too long";
        case ParseStatus::BadCharacter: return "non-printable character";
        case ParseStatus::NoChecksum: return "no '*' checksum";
        case ParseStatus::BadChecksum: return "checksum mismatch";
        case ParseStatus::BadSequence: return "bad sequence number";
        case ParseStatus::NoWord: return "no command word";
        case ParseStatus::BadArgument: return "bad argument";
    }
    return "?";
}

std::uint16_t crc16(std::string_view bytes) {
    std::uint16_t crc = 0xFFFF;
    for (unsigned char b : bytes) {
        crc ^= static_cast<std::uint16_t>(b) << 8;
        for (int k = 0; k < 8; ++k)
            crc =
                (crc & 0x8000) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021) : static_cast<std::uint16_t>(crc << 1);
    }
    return crc;
}

namespace {

int hexValue(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

bool isWordChar(char c) { return c >= 'A' && c <= 'Z'; }

}  // namespace

ParseResult parseLine(std::string_view line) noexcept {
    ParseResult r;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) return r;
    if (line.size() > kMaxLineLength) {
        r.status = ParseStatus::TooLong;
        return r;
    }
    for (char c : line)
        if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7E) {
            r.status = ParseStatus::BadCharacter;
            return r;
        }
    const std::size_t star = line.rfind('*');
    if (star == std::string_view::npos || line.size() - star != 5) {
        r.status = ParseStatus::NoChecksum;
        return r;
    }
    unsigned crc = 0;
    for (std::size_t k = star + 1; k < line.size(); ++k) {
        const int h = hexValue(line[k]);
        if (h < 0) {
            r.status = ParseStatus::NoChecksum;
            return r;
        }
        crc = crc * 16 + static_cast<unsigned>(h);
    }
    const std::string_view body = line.substr(0, star);
    if (crc16(body) != crc) {
        r.status = ParseStatus::BadChecksum;
        return r;
    }
    // Tokens separated by single spaces.
    std::vector<std::string_view> tok;
    std::size_t p = 0;
    while (p <= body.size()) {
        const std::size_t q = body.find(' ', p);
        const std::size_t e = q == std::string_view::npos ? body.size() : q;
        tok.push_back(body.substr(p, e - p));
        if (q == std::string_view::npos) break;
        p = q + 1;
    }
    if (tok.empty() || tok[0].empty() || tok[0].size() > 5) {
        r.status = ParseStatus::BadSequence;
        return r;
    }
    std::uint32_t seq = 0;
    for (char c : tok[0]) {
        if (c < '0' || c > '9') {
            r.status = ParseStatus::BadSequence;
            return r;
        }
        seq = seq * 10 + static_cast<std::uint32_t>(c - '0');
    }
    if (seq > 65535) {
        r.status = ParseStatus::BadSequence;
        return r;
    }
    if (tok.size() < 2 || tok[1].empty() || tok[1].size() > 16) {
        r.status = ParseStatus::NoWord;
        return r;
    }
    for (char c : tok[1])
        if (!isWordChar(c)) {
            r.status = ParseStatus::NoWord;
            return r;
        }
    Message m;
    m.seq = seq;
    m.word = std::string(tok[1]);
    for (std::size_t k = 2; k < tok.size(); ++k) {
        if (tok[k].empty() || tok[k].find('*') != std::string_view::npos) {
            r.status = ParseStatus::BadArgument;
            return r;
        }
        m.args.emplace_back(tok[k]);
    }
    r.status = ParseStatus::Ok;
    r.message = std::move(m);
    return r;
}

std::string encodeLine(const Message& m) {
    ANICOAT_CHECK(m.seq <= 65535, "sequence number out of range");
    ANICOAT_CHECK(!m.word.empty(), "message without a word");
    std::string body = std::to_string(m.seq) + " " + m.word;
    for (const auto& a : m.args) {
        ANICOAT_CHECK(!a.empty(), "empty protocol argument");
        for (char c : a)
            ANICOAT_CHECK(c > 0x20 && c <= 0x7E && c != '*',
                          "protocol argument with a space, '*' or control character");
        body += ' ';
        body += a;
    }
    char crc[8];
    std::snprintf(crc, sizeof crc, "*%04X\n", crc16(body));
    ANICOAT_CHECK(body.size() + 5 <= kMaxLineLength, "protocol line too long");
    return body + crc;
}

void LineAssembler::feed(const char* data, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
        const char c = data[k];
        if (c == '\n') {
            if (m_discarding) {
                m_discarding = false;
            } else {
                m_lines.push_back(std::move(m_buffer));
            }
            m_buffer.clear();
            continue;
        }
        if (m_discarding) continue;
        m_buffer.push_back(c);
        if (m_buffer.size() > kMaxLineLength + 1) {
            m_buffer.clear();
            m_discarding = true;
            ++m_dropped;
        }
    }
}

std::optional<std::string> LineAssembler::next() {
    if (m_head >= m_lines.size()) {
        m_lines.clear();
        m_head = 0;
        return std::nullopt;
    }
    return std::move(m_lines[m_head++]);
}

namespace {
constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
int b64Value(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}
}  // namespace

std::string base64Encode(const std::uint8_t* d, std::size_t n) {
    std::string s;
    s.reserve((n + 2) / 3 * 4);
    for (std::size_t i = 0; i < n; i += 3) {
        const std::uint32_t v = (std::uint32_t(d[i]) << 16) | (i + 1 < n ? std::uint32_t(d[i + 1]) << 8 : 0) |
                                (i + 2 < n ? std::uint32_t(d[i + 2]) : 0);
        s += kB64[(v >> 18) & 63];
        s += kB64[(v >> 12) & 63];
        s += i + 1 < n ? kB64[(v >> 6) & 63] : '=';
        s += i + 2 < n ? kB64[v & 63] : '=';
    }
    return s;
}

bool base64Decode(std::string_view t, std::vector<std::uint8_t>& out) noexcept {
    try {
        out.clear();
        if (t.size() % 4 != 0) return false;
        out.reserve(t.size() / 4 * 3);
        for (std::size_t i = 0; i < t.size(); i += 4) {
            int v[4];
            int pad = 0;
            for (int k = 0; k < 4; ++k) {
                const char c = t[i + k];
                if (c == '=') {
                    if (i + 4 != t.size() || k < 2) return false;
                    v[k] = 0;
                    ++pad;
                } else {
                    if (pad) return false;
                    v[k] = b64Value(c);
                    if (v[k] < 0) return false;
                }
            }
            const std::uint32_t x = (std::uint32_t(v[0]) << 18) | (std::uint32_t(v[1]) << 12) |
                                    (std::uint32_t(v[2]) << 6) | std::uint32_t(v[3]);
            out.push_back(static_cast<std::uint8_t>(x >> 16));
            if (pad < 2) out.push_back(static_cast<std::uint8_t>(x >> 8));
            if (pad < 1) out.push_back(static_cast<std::uint8_t>(x));
        }
        return true;
    } catch (...) {
        return false;
    }
}

bool parseDouble(const std::string& s, double& out) noexcept {
    if (s.empty()) return false;
    const char* b = s.data();
    const char* e = b + s.size();
    const auto r = std::from_chars(b, e, out);
    return r.ec == std::errc() && r.ptr == e && std::isfinite(out);
}

bool parseUnsigned(const std::string& s, std::uint64_t& out) noexcept {
    if (s.empty()) return false;
    const char* b = s.data();
    const char* e = b + s.size();
    const auto r = std::from_chars(b, e, out);
    return r.ec == std::errc() && r.ptr == e;
}

}  // namespace anicoat::device
