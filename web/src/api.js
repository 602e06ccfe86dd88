// Talks to pinholed's /api/v1: every request carries the token when the
// daemon wants one (asked once, kept in sessionStorage, never in a URL).
const TOKEN_KEY = 'pinhole-token';
let askToken = null; // set by the page: resolves with a token the user typed
let asking = null;   // the question on screen, shared by every request that met a 401

export function setTokenPrompt(prompt) { askToken = prompt; }
export function hasToken() { return !!sessionStorage.getItem(TOKEN_KEY); }

function headers(extra = {}) {
  const h = { ...extra };
  const token = sessionStorage.getItem(TOKEN_KEY);
  if (token) h.Authorization = `Bearer ${token}`;
  return h;
}

// fetch() with the token; a 401 asks for it and tries once more.
export async function call(path, options = {}) {
  for (let attempt = 0; ; ++attempt) {
    const res = await fetch(path, { ...options, headers: headers(options.headers) });
    if (res.status !== 401 || attempt > 0 || !askToken) return res;
    if (!asking) asking = askToken().finally(() => { asking = null; });
    sessionStorage.setItem(TOKEN_KEY, await asking);
  }
}

export async function json(path, options) {
  const res = await call(path, options);
  const body = await res.json().catch(() => ({ error: `${res.status} ${res.statusText}` }));
  return { ok: res.ok, status: res.status, body };
}

// Server-sent events over fetch (EventSource cannot send the token): calls
// onEvent(type, data) per event until the stream ends or signal aborts.
export async function follow(path, onEvent, signal) {
  const res = await call(path, { signal, headers: { Accept: 'text/event-stream' } });
  if (!res.ok || !res.body) throw new Error(`${path}: ${res.status}`);
  const reader = res.body.pipeThrough(new TextDecoderStream()).getReader();
  let buffer = '';
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return;
    buffer += value;
    let end;
    while ((end = buffer.indexOf('\n\n')) >= 0) {
      const block = buffer.slice(0, end);
      buffer = buffer.slice(end + 2);
      let type = 'message';
      const data = [];
      for (const line of block.split('\n')) {
        if (line.startsWith('event:')) type = line.slice(6).trim();
        else if (line.startsWith('data:')) data.push(line.slice(5).trimStart());
      }
      if (data.length) onEvent(type, JSON.parse(data.join('\n')));
    }
  }
}
