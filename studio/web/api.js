// Requests to the studio's API: JSON in and out, the token when the studio
// needs one, and the server's error message on a refusal.
const token = new URLSearchParams(location.search).get('token');

export const tokenQuery = token ? `?token=${encodeURIComponent(token)}` : '';

export function pieceFromPath() {
  return decodeURIComponent(location.pathname.split('/')[2] || '');
}

function headers(extra = {}) {
  return token ? { 'X-Studio-Token': token, ...extra } : extra;
}

export async function api(path, { method = 'GET', body, raw } = {}) {
  const options = { method, headers: headers() };
  if (body !== undefined) {
    options.headers['Content-Type'] = raw ? 'application/octet-stream' : 'application/json';
    options.body = raw ? body : JSON.stringify(body);
  }
  const res = await fetch(path, options);
  const type = res.headers.get('Content-Type') || '';
  const data = type.startsWith('application/json') ? await res.json() : await res.arrayBuffer();
  if (!res.ok) {
    const message = data && data.error ? data.error : `${method} ${path}: HTTP ${res.status}`;
    const error = new Error(message);
    error.status = res.status;
    throw error;
  }
  return data;
}

export async function apiBlobUrl(path) {
  const res = await fetch(path, { headers: headers() });
  if (!res.ok) throw new Error(`${path}: HTTP ${res.status}`);
  return URL.createObjectURL(await res.blob());
}
