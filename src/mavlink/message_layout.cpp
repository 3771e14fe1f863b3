#include "mavlink/message_layout.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "mavlink/crc.hpp"

namespace quadtrack::mavlink {

const FieldLayout* MessageLayout::field(std::string_view name) const {
  for (const FieldLayout& field : fields) {
    if (field.definition.name == name) return &field;
  }
  return nullptr;
}

std::size_t typeSize(std::string_view type) {
  if (type == "uint64_t" || type == "int64_t" || type == "double") return 8;
  if (type == "uint32_t" || type == "int32_t" || type == "float") return 4;
  if (type == "uint16_t" || type == "int16_t") return 2;
  if (type == "uint8_t" || type == "int8_t" || type == "char") return 1;
  return 0;
}

MessageLayout layoutOf(const MessageDefinition& definition) {
  MessageLayout layout;
  layout.id = definition.id;
  layout.name = definition.name;
  for (const FieldDefinition& field : definition.fields) {
    const std::size_t size = typeSize(field.type);
    if (size == 0) {
      throw std::invalid_argument(std::string(definition.name) + "." + std::string(field.name) + ": unknown type " +
                                  std::string(field.type));
    }
    layout.fields.push_back({field, 0, size, std::max<std::size_t>(field.array_length, 1)});
  }
  // The base fields by element size, largest first; stable, so equal sizes keep the XML's
  // order; the extensions after them as declared.
  const auto extensions = std::stable_partition(layout.fields.begin(), layout.fields.end(),
                                                [](const FieldLayout& f) { return !f.definition.extension; });
  std::stable_sort(layout.fields.begin(), extensions,
                   [](const FieldLayout& a, const FieldLayout& b) { return a.element_size > b.element_size; });
  std::size_t offset = 0;
  std::uint16_t crc = crcAccumulate(std::string(definition.name) + " ");
  for (FieldLayout& field : layout.fields) {
    field.offset = offset;
    offset += field.element_size * field.count;
    if (field.definition.extension) continue;
    layout.base_length = offset;
    crc = crcAccumulate(std::string(field.definition.type) + " ", crc);
    crc = crcAccumulate(std::string(field.definition.name) + " ", crc);
    if (field.definition.array_length > 0) crc = crcAccumulate(static_cast<std::uint8_t>(field.definition.array_length), crc);
  }
  layout.payload_length = offset;
  layout.crc_extra = static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
  return layout;
}

}  // namespace quadtrack::mavlink
