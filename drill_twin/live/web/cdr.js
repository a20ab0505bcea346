// ROS 2 messages in the browser: parse a ros2msg schema (the text the Foxglove WebSocket advertises with
// each channel, "====\nMSG: pkg/Name" sections as rosbag2 writes them) and decode CDR (XCDR1 little or
// big endian, the 4-byte encapsulation header first; alignment counted from after the header).
"use strict";

const PRIMITIVE_SIZE = {
  bool: 1, byte: 1, char: 1, int8: 1, uint8: 1, int16: 2, uint16: 2, int32: 4, uint32: 4,
  int64: 8, uint64: 8, float32: 4, float64: 8, string: 4,
};

function parseRos2msg(rootName, text) {
  // -> {root, types: {"pkg/Name": [{name, type, array: null | -1 (sequence) | N (fixed)}]}}
  const types = {};
  const sections = text.split(/^=+\s*$/m);
  sections.forEach((section, i) => {
    let name = rootName;
    const lines = section.split("\n");
    const fields = [];
    for (let raw of lines) {
      const line = raw.replace(/#.*$/, "").trim();
      if (!line) continue;
      const msgLine = line.match(/^MSG:\s*(\S+)/);
      if (msgLine) { name = msgLine[1]; continue; }
      const m = line.match(/^(\S+)\s+([A-Za-z_][A-Za-z0-9_]*)\s*(=)?/);
      if (!m || m[3]) continue;                       // a constant (TYPE NAME=VALUE) carries no data
      let type = m[1];
      let array = null;
      const arr = type.match(/^(.*)\[(<=)?(\d*)\]$/);
      if (arr) {
        type = arr[1];
        array = arr[3] === "" || arr[2] ? -1 : parseInt(arr[3], 10);
      }
      type = type.replace(/<=\d+$/, "");              // bounded string
      fields.push({ name: m[2], type, array });
    }
    if (i > 0 || fields.length) types[normalizeType(name)] = fields;
  });
  return { root: normalizeType(rootName), types };
}

function normalizeType(name, pkg) {
  const parts = name.split("/").filter((p) => p);
  if (parts.length === 3) return `${parts[0]}/${parts[2]}`;
  if (parts.length === 1) {
    if (parts[0] === "Header") return "std_msgs/Header";
    return pkg ? `${pkg}/${parts[0]}` : parts[0];
  }
  return parts.join("/");
}

class CdrReader {
  constructor(buffer, offset, length) {
    this.view = new DataView(buffer, offset, length);
    const kind = this.view.getUint8(1);              // 0x00 0x01: CDR_LE, 0x00 0x00: CDR_BE
    this.le = (kind & 1) === 1;
    this.pos = 4;
  }
  align(n) {
    const rel = this.pos - 4;
    const pad = (n - (rel % n)) % n;
    this.pos += pad;
  }
  primitive(type) {
    const v = this.view, le = this.le;
    const size = PRIMITIVE_SIZE[type];
    this.align(size);
    const p = this.pos;
    this.pos += size;
    switch (type) {
      case "bool": return v.getUint8(p) !== 0;
      case "byte": case "char": case "uint8": return v.getUint8(p);
      case "int8": return v.getInt8(p);
      case "int16": return v.getInt16(p, le);
      case "uint16": return v.getUint16(p, le);
      case "int32": return v.getInt32(p, le);
      case "uint32": return v.getUint32(p, le);
      case "int64": return Number(v.getBigInt64(p, le));
      case "uint64": return Number(v.getBigUint64(p, le));
      case "float32": return v.getFloat32(p, le);
      case "float64": return v.getFloat64(p, le);
      default: throw new Error(`unknown primitive ${type}`);
    }
  }
  string() {
    const n = this.primitive("uint32");
    const bytes = new Uint8Array(this.view.buffer, this.view.byteOffset + this.pos, Math.max(n - 1, 0));
    this.pos += n;
    return new TextDecoder().decode(bytes);
  }
}

class MessageDecoder {
  constructor(schemaName, schemaText) {
    const parsed = parseRos2msg(schemaName, schemaText);
    this.root = parsed.root;
    this.types = parsed.types;
  }
  decode(buffer, offset, length) {
    const r = new CdrReader(buffer, offset, length);
    return this.readType(r, this.root);
  }
  readValue(r, type, pkg) {
    if (type === "string" || type === "wstring") return r.string();
    if (type in PRIMITIVE_SIZE) return r.primitive(type);
    return this.readType(r, normalizeType(type, pkg));
  }
  readType(r, name) {
    const fields = this.types[name];
    if (!fields) throw new Error(`schema has no definition of ${name}`);
    const pkg = name.split("/")[0];
    const out = {};
    for (const f of fields) {
      if (f.array === null) {
        out[f.name] = this.readValue(r, f.type, pkg);
      } else {
        const n = f.array === -1 ? r.primitive("uint32") : f.array;
        const items = new Array(n);
        for (let i = 0; i < n; i++) items[i] = this.readValue(r, f.type, pkg);
        out[f.name] = items;
      }
    }
    return out;
  }
}

window.DrillCdr = { parseRos2msg, MessageDecoder };
