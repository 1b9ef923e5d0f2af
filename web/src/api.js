// The client of the studio's API (web/API.md): GET /api/scene, GET /api/state,
// POST /api/command and the events over the WebSocket /api/ws. Nothing here touches the page.

/** POST /api/command; resolves to the parsed reply ({ok: true, ...} or {ok: false, error}).
 *  A reply that is not JSON (a proxy's error page, a dropped connection) becomes
 *  {ok: false, error}, so callers handle one shape. */
export async function command(obj) {
  let response;
  try {
    response = await fetch('/api/command', {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify(obj),
    });
  } catch (err) {
    return { ok: false, error: `no answer from the server: ${err.message}` };
  }
  const text = await response.text();
  try {
    const reply = JSON.parse(text);
    if (!response.ok && reply.ok !== false) return { ok: false, error: `HTTP ${response.status}`, ...reply };
    return reply;
  } catch {
    return { ok: false, error: `HTTP ${response.status}: ${text.slice(0, 200)}` };
  }
}

async function getJson(path) {
  const response = await fetch(path, { cache: 'no-store' });
  if (!response.ok) throw new Error(`GET ${path}: HTTP ${response.status}`);
  return response.json();
}

export const getScene = () => getJson('/api/scene');
export const getState = () => getJson('/api/state');

let socket = null; // the open event socket, also used for the quick queries (socketCommand)
let nextId = 1;
const waiting = new Map(); // id -> resolve

/** A command over the event socket when it is open (no HTTP request per call: the hand drag's
 *  `ik` and the sliders' `pose` come many times a second), else by POST. Same reply shape. */
export function socketCommand(obj) {
  if (!socket || socket.readyState !== WebSocket.OPEN) return command(obj);
  const id = nextId++;
  return new Promise((resolve) => {
    waiting.set(id, resolve);
    socket.send(JSON.stringify({ ...obj, id }));
  });
}

/** Follows the server's events over the WebSocket /api/ws (web/API.md): each message is
 *  {type, seq, data}; handlers is {snapshot(data), stall(data), result(data), scene(data),
 *  population(data), message(data), open(), error(text)}. The first message after connecting is
 *  the latest snapshot. A dropped socket is opened again after a second. */
export function subscribe(handlers) {
  const url = `${location.origin.replace(/^http/, 'ws')}/api/ws`;
  const connect = () => {
    socket = new WebSocket(url);
    socket.onopen = () => handlers.open?.();
    socket.onmessage = (event) => {
      let message;
      try {
        message = JSON.parse(event.data);
      } catch {
        handlers.error?.('an unreadable event');
        return;
      }
      if (message.type === 'reply') {
        const resolve = waiting.get(message.id);
        waiting.delete(message.id);
        resolve?.(message.data ?? { ok: false, error: 'an empty reply' });
        return;
      }
      const data = message.data ?? {};
      if (data.seq == null && message.seq != null) data.seq = message.seq; // the envelope's order
      handlers[message.type]?.(data);
    };
    socket.onclose = () => {
      for (const resolve of waiting.values()) resolve({ ok: false, error: 'the connection closed' });
      waiting.clear();
      handlers.error?.('event stream interrupted (reconnecting)');
      setTimeout(connect, 1000);
    };
  };
  connect();
}

/** Sends at most one request at a time (over the event socket) and, while one is in flight,
 *  keeps only the latest request asked for (the joint sliders' `pose` and the hand drag's `ik`).
 *  onReply(reply, tag, ms) gets each answer with the tag given to send() and its round trip. */
export class LatestOnly {
  constructor(onReply) {
    this.onReply = onReply;
    this.busy = false;
    this.pending = null;
  }

  send(obj, tag) {
    if (this.busy) {
      this.pending = { obj, tag };
      return;
    }
    this.busy = true;
    const sent = performance.now();
    socketCommand(obj).then((reply) => {
      this.busy = false;
      this.onReply(reply, tag, performance.now() - sent);
      if (this.pending) {
        const next = this.pending;
        this.pending = null;
        this.send(next.obj, next.tag);
      }
    });
  }

  /** Resolves once nothing is in flight or pending. */
  async idle() {
    while (this.busy || this.pending) await new Promise((r) => setTimeout(r, 5));
  }
}
