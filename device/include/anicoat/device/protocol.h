// The instrument's line protocol (docs/device-protocol.md): ASCII lines
// "<seq> <WORD> <arg>...*<CRC-16 hex>\n". The parser takes arbitrary bytes and never throws.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace anicoat::device {

inline constexpr std::size_t kMaxLineLength = 4096;  // bytes before '\n'; longer lines are rejected

struct Message {
    std::uint32_t seq = 0;  // 1..65535 for requests and their replies, 0 for events
    std::string word;       // ID HOME MOVE POS LIGHT EXPOSE READ STATUS | OK ERR EVT
    std::vector<std::string> args;
    bool operator==(const Message&) const = default;
};

enum class ParseStatus { Ok, Empty, TooLong, BadCharacter, NoChecksum, BadChecksum, BadSequence, NoWord, BadArgument };

struct ParseResult {
    ParseStatus status = ParseStatus::Empty;
    Message message;  // valid only when status == Ok
    const char* what() const;
};

// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection) of the bytes before '*'.
std::uint16_t crc16(std::string_view bytes);

// Parses one line without its '\n' (a trailing '\r' is tolerated). Never throws.
ParseResult parseLine(std::string_view line) noexcept;

// Encodes a message as one line including the trailing '\n'. Arguments must be non-empty and
// printable without spaces or '*'; violations are a bug (InvariantError).
std::string encodeLine(const Message& message);

// Splits a byte stream into lines; a line longer than kMaxLineLength is dropped up to its '\n'.
class LineAssembler {
public:
    void feed(const char* data, std::size_t n);
    std::optional<std::string> next();
    std::size_t droppedOverlong() const { return m_dropped; }

private:
    std::string m_buffer;
    std::vector<std::string> m_lines;
    std::size_t m_head = 0;
    bool m_discarding = false;
    std::size_t m_dropped = 0;
};

// Base64 (RFC 4648) for image chunks.
std::string base64Encode(const std::uint8_t* data, std::size_t n);
// False on any character outside the alphabet or bad padding. Never throws.
bool base64Decode(std::string_view text, std::vector<std::uint8_t>& out) noexcept;

// Strict number parsing of one argument (whole string). Never throws.
bool parseDouble(const std::string& s, double& out) noexcept;
bool parseUnsigned(const std::string& s, std::uint64_t& out) noexcept;

}  // namespace anicoat::device
