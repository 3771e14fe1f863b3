#pragma once
// Where each field of a MAVLink message lies in its payload, derived from the message's
// definition as common.xml declares it, by the rules of the serialization specification
// (https://mavlink.io/en/guide/serialization.html#field_reordering): the fields before
// <extensions/> are sorted by the size of their element type, largest first, keeping the
// declared order among equal sizes; the extension fields follow in declared order. The
// CRC_EXTRA byte that seeds each message's checksum is computed from the same definition
// (the message name, then the type and name of each sorted base field and its array length).

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace quadtrack::mavlink {

/// A field as a message definition declares it.
struct FieldDefinition {
  std::string_view type;  ///< the XML type without its array suffix: "uint8_t", "float", "char", ...
  std::string_view name;
  std::size_t array_length = 0;  ///< N of "type[N]"; 0 for a scalar
  bool extension = false;        ///< declared after <extensions/>
};

/// A message definition: its id, name and fields in the XML's order.
struct MessageDefinition {
  std::uint32_t id = 0;
  std::string_view name;
  std::vector<FieldDefinition> fields;
};

/// A field's place in the payload.
struct FieldLayout {
  FieldDefinition definition;
  std::size_t offset = 0;        ///< bytes from the payload's start
  std::size_t element_size = 0;  ///< bytes of one element
  std::size_t count = 1;         ///< elements (array_length, or 1)
};

/// A message's payload layout and checksum seed.
struct MessageLayout {
  std::uint32_t id = 0;
  std::string_view name;
  std::vector<FieldLayout> fields;  ///< in payload order
  std::size_t base_length = 0;      ///< bytes of the fields before the extensions
  std::size_t payload_length = 0;   ///< bytes of all fields
  std::uint8_t crc_extra = 0;

  /// The field of that name, or nullptr.
  const FieldLayout* field(std::string_view name) const;
};

/// Bytes of one element of an XML type ("uint64_t" 8, "float" 4, "char" 1, ...); 0 when
/// the type is not a MAVLink type.
std::size_t typeSize(std::string_view type);

/// The layout of a definition (throws std::invalid_argument for an unknown field type).
MessageLayout layoutOf(const MessageDefinition& definition);

}  // namespace quadtrack::mavlink
