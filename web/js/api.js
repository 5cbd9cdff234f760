// Calls to `phasefusion serve` (docs/serve.md), or, in static mode, to the WebAssembly build in a
// worker (local_generator.js) with the same requests and answers. Every failure becomes an Error
// whose message is the server's (or the library's) own error text.
//
// The mode: "server" when GET v1/model answers JSON (the page came from `phasefusion serve`),
// "static" when it does not (any static file server, build/web with `make wasm`). `?mode=static`
// forces static mode under the server too; `?wasm=nosimd` picks the build without SIMD.
import {LocalGenerator} from './local_generator.js';

const params = new URLSearchParams(location.search);
let local    = null;

async function serverModel() {
    if (params.get('mode') === 'static') return null;
    try {
        const response = await fetch('v1/model', {headers: {Accept: 'application/json'}});
        if (!response.ok || !(response.headers.get('Content-Type') || '').includes('json')) return null;
        return await response.json();
    } catch {
        return null;  // no server behind this page
    }
}

// Resolves to {mode: "server" | "static", model}: the server's GET /v1/model, or in static mode
// {name, version, variant, model_bytes, timings} once the worker has loaded the model.
export const connection = serverModel().then(async (model) => {
    if (model) return {mode: 'server', model};
    local = new LocalGenerator(params.get('wasm') || '');
    return {mode: 'static', model: await local.ready};
});

async function staticBytes(request) {
    await connection.catch(() => {});
    if (!local) throw new Error('static mode is not running');
    return local.generate(request);
}

function serverOnly(what) {
    return new Error(`${what} needs \`phasefusion serve\` (this page runs in static mode)`);
}

async function failure(response) {
    let message = `${response.status} ${response.statusText}`;
    try {
        const body = await response.text();
        try {
            const json = JSON.parse(body);
            message    = json.error?.message || json.error || json.message || body || message;
        } catch {
            if (body) message = body;
        }
    } catch { /* keep the status line */
    }
    return new Error(String(message).trim());
}

async function post(path, body) {
    const response = await fetch(
        path, {method: 'POST', headers: {'Content-Type': 'application/json'}, body: JSON.stringify(body)});
    if (!response.ok) throw await failure(response);
    return response;
}

// Static mode's worker-side milliseconds of the last motion (the round trip adds the copies).
export function lastGenerateMs() { return local?.lastMs ?? null; }

async function isStatic() { return (await connection).mode === 'static'; }

// request: {prompts: [{text, seconds}], seed, fps, loop}. JSON: the `.json` motion (docs/formats.md).
export async function generateJson(request) {
    if (await isStatic()) {
        const {bytes} = await staticBytes({...request, format: 'json'});
        return new TextDecoder().decode(bytes);
    }
    const response = await post('v1/generate', {...request, format: 'json'});
    return response.text();
}

export async function generateBvh(request) {
    if (await isStatic()) {
        const {bytes} = await staticBytes({...request, format: 'bvh'});
        return new Blob([bytes], {type: 'application/x-bvh'});
    }
    const response = await post('v1/generate', {...request, format: 'bvh'});
    return response.blob();
}

// The page's scripting entry point, in both modes: the body of POST /v1/generate in, its answer out:
// the motion JSON parsed ("format": "json", the default), the BVH as text, npy and glb bytes as an
// ArrayBuffer.
export async function generate(request) {
    if (await isStatic()) {
        const {format, bytes} = await staticBytes(request);
        if (format === 'npy' || format === 'glb') return bytes;
        const text = new TextDecoder().decode(bytes);
        return format === 'bvh' ? text : JSON.parse(text);
    }
    const response = await post('v1/generate', request);
    const type     = response.headers.get('Content-Type') || '';
    if (type.includes('json')) return response.json();
    return type.startsWith('text/') || type.includes('bvh') ? response.text() : response.arrayBuffer();
}

// For tests and other pages (web/README.md), set as soon as this module runs (index.html loads it
// before the viewer): the body of POST /v1/generate in, its answer out, in either mode.
let connectedMode = null;
connection.then(({mode}) => (connectedMode = mode), () => {});
window.phasefusion = {
    generate,
    ready: connection,
    get mode() { return connectedMode; },  // "server" or "static" once known, else null
    get lastGenerateMs() { return lastGenerateMs(); }
};

// request: {text, seed, fps, ...}; answers {id, url, fps}.
export async function startStream(request) {
    if (await isStatic()) throw serverOnly('Live mode');
    const response = await post('v1/streams', request);
    return response.json();
}

export async function addStreamPrompt(id, prompt) {
    const response = await post(`v1/streams/${encodeURIComponent(id)}/prompt`, prompt);
    return response.json();  // {segment, start}: the frame where the new prompt begins
}

export async function stopStream(id) {
    await fetch(`v1/streams/${encodeURIComponent(id)}`, {method: 'DELETE'}).catch(() => {});
}

// Reads the stream's server-sent events and hands each to onEvent(name, data) until the server
// ends the stream or `signal` aborts the read. An event without an `event:` line is "message".
export async function readStream(id, onEvent, signal) {
    const response =
        await fetch(`v1/streams/${encodeURIComponent(id)}`, {headers: {Accept: 'text/event-stream'}, signal});
    if (!response.ok) throw await failure(response);
    const reader  = response.body.getReader();
    const decoder = new TextDecoder();
    let pending   = '';
    let name      = 'message';
    let data      = [];
    const line = (raw) => {
        const text = raw.endsWith('\r') ? raw.slice(0, -1) : raw;
        if (text === '') {  // a blank line ends an event
            if (data.length) onEvent(name, JSON.parse(data.join('\n')));
            name = 'message';
            data = [];
        } else if (text.startsWith('event:')) {
            name = text.slice(6).trim();
        } else if (text.startsWith('data:')) {
            data.push(text.slice(5).replace(/^ /, ''));
        }  // `id:`, `retry:` and `:` comments are not used
    };
    for (;;) {
        const {value, done} = await reader.read();
        if (done) break;
        pending += decoder.decode(value, {stream: true});
        let newline;
        while ((newline = pending.indexOf('\n')) >= 0) {
            line(pending.slice(0, newline));
            pending = pending.slice(newline + 1);
        }
    }
    pending += decoder.decode();
    if (pending) line(pending);
    line('');
}
