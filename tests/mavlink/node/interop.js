#!/usr/bin/env node
// The other side of quadtrack's MAVLink tests, on node-mavlink (an implementation written
// by others, with its own message definitions):
//   interop.js decode FILE [--tlog]     frames (or a .tlog) in, one JSON line per message out
//   interop.js encode SEED COUNT FILE   COUNT random messages of each of quadtrack's kinds
//                                       serialised to FILE, their fields as JSON lines out
// Field names are common.xml's (snake_case); 64-bit integers are decimal strings (JSON has
// no 64-bit integers), char arrays are strings. The last line of decode is the splitter's
// counts.
'use strict';
const fs = require('fs');
const { Readable } = require('stream');
const {
  MavLinkPacketSplitter, MavLinkTLogPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common,
} = require('node-mavlink');

const IDS = [0, 1, 31, 32, 76, 77, 84, 85, 105, 111, 115, 253, 331];
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

function jsonValue(value) {
  if (typeof value === 'bigint') return value.toString();
  if (Array.isArray(value)) return value.map(jsonValue);
  return value;
}

function fieldsOf(clazz, data) {
  const fields = {};
  for (const field of clazz.FIELDS) fields[field.source] = jsonValue(data[field.name]);
  return fields;
}

function decode(file, tlog) {
  const splitter = tlog ? new MavLinkTLogPacketSplitter() : new MavLinkPacketSplitter();
  const parser = new MavLinkPacketParser();
  const out = [];
  Readable.from([fs.readFileSync(file)]).pipe(splitter).pipe(parser);
  parser.on('data', (packet) => {
    const clazz = REGISTRY[packet.header.msgid];
    const line = {
      msgid: packet.header.msgid, seq: packet.header.seq, sysid: packet.header.sysid, compid: packet.header.compid,
      timestamp: packet.header.timestamp === undefined || packet.header.timestamp === null ? null : jsonValue(packet.header.timestamp),
    };
    if (clazz) line.fields = fieldsOf(clazz, packet.protocol.data(packet.payload, clazz));
    out.push(JSON.stringify(line));
  });
  parser.on('end', () => {
    out.push(JSON.stringify({ summary: { valid: splitter.validPackages, invalid: splitter.invalidPackages, unknown: splitter.unknownPackagesCount } }));
    process.stdout.write(out.join('\n') + '\n');
  });
}

// A small deterministic generator (xorshift64*), so that a seed gives the same messages.
function generator(seed) {
  let state = BigInt(seed) | 1n;
  const mask = (1n << 64n) - 1n;
  return () => {
    state ^= state >> 12n; state ^= (state << 25n) & mask; state ^= state >> 27n;
    return (state * 2685821657736338717n) & mask;
  };
}

function randomValue(next, type) {
  const bits = { int8_t: 8, uint8_t: 8, int16_t: 16, uint16_t: 16, int32_t: 32, uint32_t: 32, int64_t: 64, uint64_t: 64 };
  const base = type.replace(/\[\]$/, '').replace('uint8_t_mavlink_version', 'uint8_t');
  if (base === 'float') return Math.fround((Number(next() % 2000001n) - 1000000) / 1000);
  if (base === 'double') return (Number(next() % 2000001n) - 1000000) / 1000;
  const width = BigInt(bits[base]);
  let value = next() & ((1n << width) - 1n);
  if (base.startsWith('int') && value >= (1n << (width - 1n))) value -= 1n << width;
  return width === 64n ? value : Number(value);
}

function encode(seed, count, file) {
  const next = generator(seed);
  const frames = [];
  const lines = [];
  let seq = 0;
  for (const id of IDS) {
    const clazz = REGISTRY[id];
    for (let k = 0; k < count; ++k) {
      const message = new clazz();
      for (const field of clazz.FIELDS) {
        if (field.type.startsWith('char')) {
          message[field.name] = Array.from({ length: field.length }, () => String.fromCharCode(97 + Number(next() % 26n))).join('');
        } else if (field.length > 1) {
          message[field.name] = Array.from({ length: field.length }, () => randomValue(next, field.type));
        } else {
          message[field.name] = randomValue(next, field.type);
        }
      }
      const protocol = new MavLinkProtocolV2(1 + Number(next() % 250n), Number(next() % 256n));
      frames.push(protocol.serialize(message, seq));
      lines.push(JSON.stringify({ msgid: id, seq, sysid: protocol.sysid, compid: protocol.compid, fields: fieldsOf(clazz, message) }));
      seq = (seq + 1) % 256;
    }
  }
  fs.writeFileSync(file, Buffer.concat(frames));
  process.stdout.write(lines.join('\n') + '\n');
}

const [command, ...args] = process.argv.slice(2);
if (command === 'decode' && args.length >= 1) {
  decode(args[0], args.includes('--tlog'));
} else if (command === 'encode' && args.length === 3) {
  encode(Number(args[0]), Number(args[1]), args[2]);
} else {
  process.stderr.write('usage: interop.js decode FILE [--tlog] | encode SEED COUNT FILE\n');
  process.exit(2);
}
