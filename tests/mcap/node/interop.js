// quadtrack's MCAP files through @mcap/core, the TypeScript implementation of the MCAP
// authors (pinned by package-lock.json, installed by scripts/install-deps.sh):
//
//   node interop.js read FILE    reads FILE with McapIndexedReader and McapStreamReader
//                                (chunk, summary and data-section CRCs checked), decodes every
//                                JSON message, validates foxglove.* messages against
//                                @foxglove/schemas' JSON schemas and the others against their
//                                own schema, and prints one JSON object of what it found
//   node interop.js write FILE   writes a file with @mcap/core's McapWriter and prints its
//                                messages as JSON, for our reader to compare
//
// Any failure prints {"ok": false, "error": ...} and exits 1.
"use strict";

const fs = require("fs");
const { McapIndexedReader, McapStreamReader, McapWriter } = require("@mcap/core");
const { crc32 } = require("@foxglove/crc");
const fzstd = require("fzstd");
const Ajv = require("ajv");
const foxgloveSchemas = require("@foxglove/schemas/jsonschema");

const decompressHandlers = {
  zstd: (buffer, decompressedSize) => fzstd.decompress(buffer, new Uint8Array(Number(decompressedSize))),
};

function fail(message) {
  process.stdout.write(JSON.stringify({ ok: false, error: String(message) }) + "\n");
  process.exit(1);
}

// One validator per schema id: Foxglove's own schema for its well-known names, otherwise the
// file's JSON schema.
function makeValidators(schemasById) {
  const ajv = new Ajv({ strict: false, allErrors: false });
  const validators = new Map();
  for (const [id, schema] of schemasById) {
    if (schema.encoding !== "jsonschema") continue;
    const short = schema.name.startsWith("foxglove.") ? schema.name.slice("foxglove.".length) : null;
    const reference = short !== null ? foxgloveSchemas[short] : undefined;
    if (short !== null && reference === undefined) fail(`schema ${schema.name} is not one of @foxglove/schemas'`);
    const own = JSON.parse(new TextDecoder().decode(schema.data));
    validators.set(id, ajv.compile(reference ?? own));
  }
  return validators;
}

async function readIndexed(bytes) {
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  const validators = makeValidators(reader.schemasById);
  const byTopic = {};
  let lastLogTime = -1n;
  let ordered = true;
  for await (const message of reader.readMessages({ validateCrcs: true })) {
    const channel = reader.channelsById.get(message.channelId);
    const entry = (byTopic[channel.topic] ??= { count: 0, json_errors: 0, schema_errors: 0, first_error: null });
    entry.count += 1;
    if (message.logTime < lastLogTime) ordered = false;
    lastLogTime = message.logTime;
    if (channel.messageEncoding !== "json") continue;
    let value;
    try {
      value = JSON.parse(new TextDecoder().decode(message.data));
    } catch (e) {
      entry.json_errors += 1;
      entry.first_error ??= String(e);
      continue;
    }
    const validate = validators.get(channel.schemaId);
    if (validate && !validate(value)) {
      entry.schema_errors += 1;
      entry.first_error ??= JSON.stringify(validate.errors.slice(0, 3));
    }
  }
  // The data section's CRC: @mcap/core hands it over without checking it.
  let dataSection = "absent";
  if (reader.dataSectionCrc !== undefined) {
    const actual = crc32(bytes.subarray(0, Number(reader.dataEndOffset)));
    if (actual !== reader.dataSectionCrc) fail(`data section CRC ${actual}, Data End says ${reader.dataSectionCrc}`);
    dataSection = "ok";
  }
  const statistics = reader.statistics;
  return {
    profile: reader.header.profile,
    library: reader.header.library,
    schemas: [...reader.schemasById.values()].map((s) => ({ id: s.id, name: s.name, encoding: s.encoding })),
    channels: [...reader.channelsById.values()].map((c) => ({
      id: c.id,
      topic: c.topic,
      schema: c.schemaId === 0 ? "" : reader.schemasById.get(c.schemaId).name,
      message_encoding: c.messageEncoding,
      metadata: Object.fromEntries(c.metadata),
    })),
    topics: byTopic,
    log_time_ordered: ordered,
    chunk_indexes: reader.chunkIndexes.length,
    statistics: statistics && {
      message_count: Number(statistics.messageCount),
      schema_count: statistics.schemaCount,
      channel_count: statistics.channelCount,
      chunk_count: statistics.chunkCount,
      message_start_time: statistics.messageStartTime.toString(),
      message_end_time: statistics.messageEndTime.toString(),
      channel_message_counts: Object.fromEntries(
        [...statistics.channelMessageCounts].map(([id, count]) => [String(id), Number(count)])),
    },
    summary_crc: reader.footer.summaryCrc === 0 ? "absent" : "ok",
    data_section_crc: dataSection,
  };
}

function readStream(bytes) {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true, includeChunks: true });
  reader.append(bytes);
  const counts = {};
  const channels = new Map();
  let chunks = 0;
  let dataEnd = false;
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type === "Channel") channels.set(record.id, record.topic);
    if (record.type === "Chunk") chunks += 1;
    if (record.type === "DataEnd") dataEnd = true;
    if (record.type === "Message") {
      const topic = channels.get(record.channelId);
      counts[topic] = (counts[topic] ?? 0) + 1;
    }
  }
  if (!reader.done()) fail("McapStreamReader did not reach the footer and the closing magic");
  return { counts, chunks, data_end: dataEnd };
}

async function read(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const indexed = await readIndexed(bytes);
  const stream = readStream(bytes);
  process.stdout.write(JSON.stringify({ ok: true, size: bytes.length, indexed, stream }) + "\n");
}

// A file of three channels (JSON with its schema, JSON without one, and raw bytes), small
// chunks so there are several, uncompressed (fzstd only decompresses).
async function write(file) {
  const parts = [];
  let position = 0n;
  const writable = {
    position: () => position,
    write: async (buffer) => {
      parts.push(Buffer.from(buffer));
      position += BigInt(buffer.byteLength);
    },
  };
  const writer = new McapWriter({ writable, chunkSize: 512 });
  await writer.start({ profile: "", library: "@mcap/core interop test" });
  const encoder = new TextEncoder();
  const schemaId = await writer.registerSchema({
    name: "interop.Reading",
    encoding: "jsonschema",
    data: encoder.encode(JSON.stringify({ type: "object", properties: { k: { type: "integer" } } })),
  });
  const channels = [
    await writer.registerChannel({ schemaId, topic: "/readings", messageEncoding: "json", metadata: new Map([["unit", "m"]]) }),
    await writer.registerChannel({ schemaId: 0, topic: "/notes", messageEncoding: "json", metadata: new Map() }),
    await writer.registerChannel({ schemaId: 0, topic: "/raw", messageEncoding: "", metadata: new Map() }),
  ];
  const messages = [];
  for (let k = 0; k < 120; ++k) {
    const channel = k % 3;
    const data = channel === 2 ? Uint8Array.from([k, 255 - k, 0, 7]) : encoder.encode(JSON.stringify({ k, text: `message ${k}` }));
    // Log times out of order across channels, as recorders meet them.
    const logTime = BigInt(1000000 * k + (channel === 1 ? 1500000 : 0));
    const message = { channelId: channels[channel], sequence: k, logTime, publishTime: logTime + 7n, data };
    await writer.addMessage(message);
    messages.push({
      channel: channels[channel],
      sequence: k,
      log_time: logTime.toString(),
      publish_time: (logTime + 7n).toString(),
      data: Buffer.from(data).toString("base64"),
    });
  }
  await writer.end();
  fs.writeFileSync(file, Buffer.concat(parts));
  process.stdout.write(JSON.stringify({ ok: true, messages }) + "\n");
}

const [command, file] = process.argv.slice(2);
const commands = { read, write };
if (!commands[command] || !file) fail("usage: node interop.js read|write FILE");
commands[command](file).catch((e) => fail(e && e.stack ? e.stack : e));
