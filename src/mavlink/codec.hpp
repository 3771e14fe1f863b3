#pragma once
// Messages to payloads and frames and back. The struct's visitFields names each field;
// its offset comes from the catalog's layout, and its C++ type must be the XML's (a
// mismatch is a programming error: std::logic_error, caught by the tests of every message).
// Payloads are little-endian, as the wire is; a received payload shorter than the layout
// (trailing zeros truncated, or an older sender without the extensions) reads as zeros.

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "mavlink/frame.hpp"
#include "mavlink/message_catalog.hpp"

namespace quadtrack::mavlink {

static_assert(std::endian::native == std::endian::little, "the payload codec copies little-endian memory as it is");

namespace detail {

// The XML type of a C++ field type.
template <typename T>
constexpr std::string_view xmlType() {
  if constexpr (std::is_same_v<T, std::uint8_t>) return "uint8_t";
  if constexpr (std::is_same_v<T, std::int8_t>) return "int8_t";
  if constexpr (std::is_same_v<T, char>) return "char";
  if constexpr (std::is_same_v<T, std::uint16_t>) return "uint16_t";
  if constexpr (std::is_same_v<T, std::int16_t>) return "int16_t";
  if constexpr (std::is_same_v<T, std::uint32_t>) return "uint32_t";
  if constexpr (std::is_same_v<T, std::int32_t>) return "int32_t";
  if constexpr (std::is_same_v<T, std::uint64_t>) return "uint64_t";
  if constexpr (std::is_same_v<T, std::int64_t>) return "int64_t";
  if constexpr (std::is_same_v<T, float>) return "float";
  if constexpr (std::is_same_v<T, double>) return "double";
}

template <typename T>
struct FieldShape {
  using Element = T;
  static constexpr std::size_t kCount = 0;  // a scalar
};
template <typename T, std::size_t N>
struct FieldShape<std::array<T, N>> {
  using Element = T;
  static constexpr std::size_t kCount = N;
};

// The layout of `name`, checked against the C++ field that binds it.
template <typename Field>
const FieldLayout& boundField(const MessageLayout& layout, std::string_view name) {
  using Shape = FieldShape<std::remove_const_t<Field>>;
  const FieldLayout* field = layout.field(name);
  if (field == nullptr || field->definition.type != xmlType<typename Shape::Element>() ||
      field->definition.array_length != Shape::kCount) {
    throw std::logic_error(std::string(layout.name) + "." + std::string(name) + ": the struct's field does not match common.xml");
  }
  return *field;
}

}  // namespace detail

/// The message's full-length payload (extensions included, nothing truncated).
template <typename Message>
std::vector<std::uint8_t> encodePayload(const Message& message, const MessageLayout& layout) {
  std::vector<std::uint8_t> payload(layout.payload_length, 0);
  Message::visitFields(message, [&](std::string_view name, const auto& value) {
    const FieldLayout& field = detail::boundField<std::remove_reference_t<decltype(value)>>(layout, name);
    std::memcpy(payload.data() + field.offset, &value, field.element_size * field.count);
  });
  return payload;
}

/// The message from a payload as received, zero-extended to the layout's length.
template <typename Message>
Message decodePayload(std::span<const std::uint8_t> payload, const MessageLayout& layout) {
  std::vector<std::uint8_t> full(layout.payload_length, 0);
  if (!payload.empty()) std::memcpy(full.data(), payload.data(), std::min(payload.size(), full.size()));
  Message message;
  Message::visitFields(message, [&](std::string_view name, auto& value) {
    const FieldLayout& field = detail::boundField<std::remove_reference_t<decltype(value)>>(layout, name);
    std::memcpy(&value, full.data() + field.offset, field.element_size * field.count);
  });
  return message;
}

/// The frame carrying the message (throws std::logic_error when the catalog lacks it).
template <typename Message>
std::vector<std::uint8_t> encodeMessage(const Message& message, const FrameHeader& header, const MessageCatalog& catalog) {
  const MessageLayout* layout = catalog.find(Message::kId);
  if (layout == nullptr) throw std::logic_error("encodeMessage: the catalog lacks message " + std::to_string(Message::kId));
  return encodeFrame(header, Message::kId, encodePayload(message, *layout), layout->crc_extra);
}

/// The message a frame carries, or nullopt when the frame carries another.
template <typename Message>
std::optional<Message> decodeMessage(const Frame& frame, const MessageCatalog& catalog) {
  if (frame.message_id != Message::kId) return std::nullopt;
  const MessageLayout* layout = catalog.find(Message::kId);
  if (layout == nullptr) return std::nullopt;
  return decodePayload<Message>(frame.payload, *layout);
}

}  // namespace quadtrack::mavlink
