// A small client of the Foxglove WebSocket protocol (subprotocol foxglove.sdk.v1): serverInfo and
// advertise/unadvertise as JSON text, subscribe with {"op": "subscribe"}, message data as binary frames
// (opcode 0x01, uint32 subscription id, uint64 log time in ns, payload), all little endian.
"use strict";

class FoxgloveLiveClient {
  constructor(url, { topics, onMessage, onStatus, onChannels }) {
    this.url = url;
    this.wanted = topics;            // null: subscribe to every advertised channel
    this.onMessage = onMessage;
    this.onStatus = onStatus || (() => {});
    this.onChannels = onChannels || (() => {});
    this.channels = new Map();       // channel id -> {topic, schemaName, decoder}
    this.subs = new Map();           // subscription id -> channel id
    this.nextSub = 1;
    this.closed = false;
    this.connect();
  }
  connect() {
    if (this.closed) return;
    this.onStatus("connecting", this.url);
    const ws = new WebSocket(this.url, ["foxglove.sdk.v1"]);
    ws.binaryType = "arraybuffer";
    this.ws = ws;
    ws.onopen = () => this.onStatus("connected", this.url);
    ws.onclose = () => {
      this.channels.clear();
      this.subs.clear();
      this.onStatus("disconnected", this.url);
      if (!this.closed) setTimeout(() => this.connect(), 1000);
    };
    ws.onerror = () => {};           // onclose follows and reconnects
    ws.onmessage = (ev) => (typeof ev.data === "string" ? this.text(JSON.parse(ev.data)) : this.binary(ev.data));
  }
  text(msg) {
    if (msg.op === "advertise") {
      const subscribe = [];
      for (const ch of msg.channels) {
        let decoder = null;
        if (ch.encoding === "cdr" && ch.schemaEncoding === "ros2msg") {
          decoder = new window.DrillCdr.MessageDecoder(ch.schemaName, ch.schema);
        }
        this.channels.set(ch.id, { topic: ch.topic, schemaName: ch.schemaName, decoder });
        if (decoder && (this.wanted === null || this.wanted.some((w) => ch.topic === w || ch.topic.includes(w)))) {
          const id = this.nextSub++;
          this.subs.set(id, ch.id);
          subscribe.push({ id, channelId: ch.id });
        }
      }
      if (subscribe.length) this.ws.send(JSON.stringify({ op: "subscribe", subscriptions: subscribe }));
      this.onChannels([...this.channels.values()]);
    } else if (msg.op === "unadvertise") {
      for (const id of msg.channelIds) this.channels.delete(id);
      this.onChannels([...this.channels.values()]);
    }
  }
  binary(buf) {
    const view = new DataView(buf);
    if (view.getUint8(0) !== 1) return;
    const ch = this.channels.get(this.subs.get(view.getUint32(1, true)));
    if (!ch) return;
    const logTimeNs = Number(view.getBigUint64(5, true));
    const msg = ch.decoder.decode(buf, 13, buf.byteLength - 13);
    this.onMessage(ch.topic, msg, logTimeNs);
  }
  close() {
    this.closed = true;
    if (this.ws) this.ws.close();
  }
}

window.FoxgloveLiveClient = FoxgloveLiveClient;
