// Calls to `phasefusion serve` (docs/serve.md). Every failure becomes an Error whose message is the
// server's own error text when it sent one.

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

export async function modelInfo() {
    const response = await fetch('v1/model');
    if (!response.ok) throw await failure(response);
    return response.json();
}

// request: {prompts: [{text, seconds}], seed, fps, loop}. JSON: the `.json` motion (docs/formats.md).
export async function generateJson(request) {
    const response = await post('v1/generate', {...request, format: 'json'});
    return response.text();
}

export async function generateBvh(request) {
    const response = await post('v1/generate', {...request, format: 'bvh'});
    return response.blob();
}

// request: {text, seed, fps, ...}; answers {id, url, fps}.
export async function startStream(request) {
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
