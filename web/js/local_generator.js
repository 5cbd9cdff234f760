// The static mode's side in the page (web/README.md): starts js/generate_worker.js with the
// WebAssembly build this browser can run (SIMD128 where it validates, else the plain one) and hands
// it requests, one at a time, in order. Nothing here blocks the page: the model loads and every
// motion is made in the worker.

// The smallest module that uses a SIMD128 instruction (i8x16.splat, v128 result): valid exactly
// where the browser has WebAssembly SIMD.
const kSimdProbe = new Uint8Array([
    0, 97, 115, 109, 1,  0, 0, 0, 1,  5, 1,   96, 0,   1,  123, 3,
    2, 1,  0,   10,  10, 1, 8, 0, 65, 0, 253, 15, 253, 98, 11
]);

export function hasWasmSimd() {
    try {
        return typeof WebAssembly === 'object' && WebAssembly.validate(kSimdProbe);
    } catch {
        return false;
    }
}

export class LocalGenerator {
    // variant: 'simd', 'nosimd', or '' (this browser's best). The worker starts fetching the module
    // and the model at once; `ready` resolves to {name, version, variant, model_bytes, timings}
    // (timings: the worker's instantiate_ms, model_fetch_ms and load_ms, and worker_created_ms).
    constructor(variant = '') {
        this.variant = variant || (hasWasmSimd() ? 'simd' : 'nosimd');
        this.pending = new Map();
        this.nextId  = 1;
        this.created = performance.now();  // the page's clock: from the navigation's start
        this.worker  = new Worker(new URL('./generate_worker.js', import.meta.url));

        this.ready = new Promise((resolve, reject) => {
            this.onReady = resolve;
            this.onFail  = reject;
        });

        this.worker.onmessage = (event) => this.receive(event.data);

        this.worker.onerror = (event) => {
            this.onFail(new Error(`the generation worker failed: ${event.message || 'no message'}`));
            event.preventDefault();
        };
        this.worker.postMessage({type: 'init', variant: this.variant});
    }

    receive(m) {
        if (m.type === 'ready') {
            m.timings.worker_created_ms = this.created;
            this.info                   = m;
            this.onReady(m);
        } else if (m.type === 'error' && m.id === null) {
            this.onFail(Object.assign(new Error(m.message), {code: m.code}));
        } else {
            this.settle(m);
        }
    }

    settle(m) {
        const call = this.pending.get(m.id);
        if (!call) return;
        this.pending.delete(m.id);
        if (m.type === 'error')
            call.reject(Object.assign(new Error(m.message), {code: m.code}));
        else {
            this.lastMs = m.ms;
            call.resolve(m);
        }
    }

    // request: the body of POST /v1/generate (an object). Resolves to {format, bytes (ArrayBuffer),
    // ms (the worker's time for this motion)}; rejects with the library's message (and .code: the
    // server's error code for it, e.g. "bad_request").
    async generate(request) {
        await this.ready;
        const id = this.nextId++;
        return new Promise((resolve, reject) => {
            this.pending.set(id, {resolve, reject});
            this.worker.postMessage({type: 'generate', id, request: JSON.stringify(request)});
        });
    }
}
