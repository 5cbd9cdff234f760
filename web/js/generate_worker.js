// The viewer's static mode (web/README.md): generation in this Web Worker, on the C API compiled to
// WebAssembly (web/wasm/, `make wasm`), so the page never waits on it. A classic worker, not a module
// one: emscripten's glue is a script that importScripts() loads.
//
// Messages in:  {type: 'init', variant: 'simd' | 'nosimd'}
//               {type: 'generate', id, request}   (request: the body of POST /v1/generate, a string)
// Messages out: {type: 'ready', name, version, variant, model_bytes, timings}
//               {type: 'result', id, format, bytes (ArrayBuffer, transferred), ms}
//               {type: 'error', id, code, message}   (id null: the init failed)
'use strict';

const base = new URL('..', self.location.href);  // the viewer's folder (build/web)
let M      = null;
let model  = 0;

// pf_status (include/phasefusion.h) -> the code POST /v1/generate answers for the same failure.
const kCodes = {
    1: 'bad_request',
    2: 'io',
    3: 'cancelled',
    4: 'internal',
    5: 'unsupported'
};

function cString(text) {
    const n = M.lengthBytesUTF8(text) + 1;
    const p = M._malloc(n);
    M.stringToUTF8(text, p, n);
    return p;
}

function lastError(status) {
    const error = new Error(M.UTF8ToString(M._pf_last_error()) || `status ${status}`);
    error.code  = kCodes[status] || 'internal';
    return error;
}

async function init(variant) {
    const started = performance.now();
    const modelResponse =
        fetch(new URL('models/phasefusion-default.pfb', base));  // beside the module's download
    try {
        importScripts(new URL(`wasm/phasefusion-${variant}.js`, base).href);
    } catch (error) {
        throw new Error(
            `cannot load wasm/phasefusion-${variant}.js (${error.message}): ` +
            'this folder has no browser build; run `make wasm`');
    }
    M                  = await createPhaseFusion({locateFile: (file) => new URL(`wasm/${file}`, base).href});
    const instantiated = performance.now();
    const response     = await modelResponse;
    if (!response.ok)
        throw new Error(`models/phasefusion-default.pfb: ${response.status} ${response.statusText}`);
    const bytes   = new Uint8Array(await response.arrayBuffer());
    const fetched = performance.now();
    M.FS.writeFile('/model.pfb', bytes, {canOwn: true});  // MEMFS keeps this array: no copy
    const out  = M._malloc(4);
    const path = cString('/model.pfb');
    try {
        const status = M._pf_model_load(path, out);
        if (status !== 0) throw lastError(status);
        model = M.getValue(out, 'i32');
    } finally {
        M._free(path);
        M._free(out);
        M.FS.unlink('/model.pfb');  // the weights are unpacked: the file's 16 MB can go
    }
    const loaded = performance.now();
    return {
        name: M.UTF8ToString(M._pf_model_name(model)),
        version: M.UTF8ToString(M._pf_version()),
        variant: M._pf_wasm_simd() ? 'simd' : 'nosimd',
        model_bytes: bytes.length,
        timings: {
            instantiate_ms: instantiated - started,
            model_fetch_ms: fetched - started,
            load_ms: loaded - fetched,
        },
    };
}

function generate(request) {
    const started = performance.now();
    const body    = cString(request);
    const out     = M._malloc(12);  // pf_result*, then const char* data and size_t size
    let result    = 0;
    try {
        let status = M._pf_generate_json(model, body, 0, 0, out);
        if (status !== 0) throw lastError(status);
        result = M.getValue(out, 'i32');
        status = M._pf_result_file_default(result, out + 4, out + 8);
        if (status !== 0) throw lastError(status);
        const data = M.getValue(out + 4, 'i32'), size = M.getValue(out + 8, 'i32');
        // A copy out of the module's memory, which the next call may grow (detaching views on it).
        const bytes = M.HEAPU8.slice(data, data + size).buffer;
        return {bytes, ms: performance.now() - started};
    } finally {
        if (result) M._pf_result_free(result);
        M._free(out);
        M._free(body);
    }
}

let ready      = null;
self.onmessage = async (event) => {
    const message = event.data;
    if (message.type === 'init') {
        ready = init(message.variant);
        try {
            self.postMessage({type: 'ready', ...(await ready)});
        } catch (error) {
            self.postMessage({
                type: 'error',
                id: null,
                code: error.code || 'internal',
                message: String(error.message || error)
            });
        }
        return;
    }
    if (message.type === 'generate') {
        try {
            await ready;
            const format      = formatOf(message.request);
            const {bytes, ms} = generate(message.request);
            self.postMessage({type: 'result', id: message.id, format, bytes, ms}, [bytes]);
        } catch (error) {
            self.postMessage({
                type: 'error',
                id: message.id,
                code: error.code || 'internal',
                message: String(error.message || error)
            });
        }
    }
};

// The body's "format" (default json), for the page to decode the bytes; the library checks it.
function formatOf(request) {
    try {
        const format = JSON.parse(request).format;
        return typeof format === 'string' ? format : 'json';
    } catch {
        return 'json';
    }
}
