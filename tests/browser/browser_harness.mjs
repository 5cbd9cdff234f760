// What the browser tests share (viewer_test.mjs, path_test.mjs, static_test.mjs): failures and
// their messages, a timed log, playwright-core from web/node_modules, `phasefusion serve --port 0`
// started and stopped, waiting on the page, and the end of a test (watchdog, signals, exit code).
import {spawn} from 'node:child_process';
import fs from 'node:fs';
import {createRequire} from 'node:module';
import path from 'node:path';
import {fileURLToPath} from 'node:url';

const here    = path.dirname(fileURLToPath(import.meta.url));
export const webDir = path.resolve(here, '../../web');
const started = Date.now();

// A failed check: its message is all the report says (other errors print their stack).
export class Failure extends Error {}
export function expect(condition, message) {
    if (!condition) throw new Failure(message);
}

// A log line with the test's name and the seconds since it started.
export function makeLog(name) {
    return (message) => console.log(`[${name} ${((Date.now() - started) / 1000).toFixed(1)} s] ${message}`);
}

export function loadPlaywright() {
    const require = createRequire(path.join(webDir, 'package.json'));
    try {
        return require('playwright-core');
    } catch {
        throw new Failure(
            `playwright-core is not installed in ${webDir}/node_modules: ` +
            'run scripts/install-deps.sh (it runs `npm ci` in web/), or `cd web && npm ci`');
    }
}

// The options of a test that drives `phasefusion serve`: --binary (or --url of a running server),
// --out, --web-dir, --screenshot (default: the environment variable `screenshotVariable`), and
// PF_CHROMIUM for the browser.
export function parseServerTestArgs(argv, screenshotVariable) {
    const args = {
        binary: null,
        out: null,
        url: null,
        'web-dir': null,
        screenshot: process.env[screenshotVariable] || null,
        chromium: process.env.PF_CHROMIUM || '/usr/bin/chromium'
    };
    for (let i = 0; i < argv.length; i += 2) {
        const key = argv[i].replace(/^--/, '');
        if (!(key in args) || argv[i + 1] === undefined)
            throw new Error(`unknown or incomplete option ${argv[i]}`);
        args[key] = argv[i + 1];
    }
    if (!args.url && !args.binary)
        throw new Error('give --binary PATH/phasefusion (or --url of a running server)');
    if (!args.out) throw new Error('give --out DIR (downloads, the screenshot and the server log go there)');
    return args;
}

// Starts `phasefusion serve --port 0`; resolves with its URL from the first stdout line.
export function startServer(binary, servedDir, outDir) {
    const logPath   = path.join(outDir, 'serve.log');
    const logFile   = fs.createWriteStream(logPath);
    const serveArgs = ['serve', '--port', '0', ...(servedDir ? ['--web-dir', servedDir] : [])];
    const child     = spawn(binary, serveArgs, {stdio: ['ignore', 'pipe', 'pipe']});
    child.stderr.pipe(logFile);
    const url = new Promise((resolve, reject) => {
        let stdout  = '';
        const timer = setTimeout(
            () => reject(new Failure(`serve printed no "listening on" line within 30 s (${logPath})`)),
            30000);
        child.stdout.on('data', (chunk) => {
            logFile.write(chunk);
            stdout += chunk;
            const match = stdout.match(/listening on (http:\/\/\S+)/);
            if (match) {
                clearTimeout(timer);
                resolve(match[1].replace(/\/$/, ''));
            }
        });
        child.on('error', (error) => reject(new Failure(`cannot start ${binary} serve: ${error.message}`)));
        child.on('exit', (code, signal) => {
            clearTimeout(timer);
            reject(new Failure(`serve exited (${signal || code}) before listening; its log: ${logPath}`));
        });
    });
    return {child, url, logPath};
}

export async function stopServer(server) {
    if (!server || server.child.exitCode !== null || server.child.signalCode !== null) return;
    const exited = new Promise((resolve) => server.child.once('exit', resolve));
    server.child.kill('SIGTERM');
    const timer = setTimeout(() => server.child.kill('SIGKILL'), 5000);
    await exited;
    clearTimeout(timer);
}

export async function waitForHealth(url) {
    const deadline = Date.now() + 30000;
    for (;;) {
        try {
            const response = await fetch(`${url}/healthz`);
            if (response.ok) return;
        } catch { /* not up yet */
        }
        expect(Date.now() < deadline, `${url}/healthz did not answer 200 within 30 s`);
        await new Promise((resolve) => setTimeout(resolve, 100));
    }
}

// Waits until fn() (run in the page) is truthy; fails with `what` after `ms`.
export async function until(page, what, fn, arg, ms = 20000) {
    try {
        await page.waitForFunction(fn, arg, {timeout: ms, polling: 100});
    } catch {
        const status = await page.locator('#status').textContent().catch(() => '?');
        throw new Failure(`${what}: not within ${ms / 1000} s (page status: "${status}")`);
    }
}


// Runs a test, `run(parse(argv))`, and exits: 0, or 1 after "NAME: FAILED: ..." (a Failure's message,
// any other error's stack) and, with `serveLog`, the last lines of OUT/serve.log. A watchdog ends it
// after `watchdogS`, before ctest's TIMEOUT would kill it; with `signals`, SIGINT and SIGTERM end it
// the same way, so that the 'exit' handler in run() always takes the server down with it.
export async function runTest(name, {watchdogS, signals = false, serveLog = false}, parse, run) {
    setTimeout(() => {
        console.error(`${name}: FAILED: still running after ${watchdogS} s`);
        process.exit(1);
    }, watchdogS * 1000).unref();
    if (signals)
        for (const signal of ['SIGINT', 'SIGTERM']) {
            process.on(signal, () => {
                console.error(`${name}: FAILED: ${signal}`);
                process.exit(1);
            });
        }
    let args;
    try {
        args = parse(process.argv.slice(2));
        await run(args);
        process.exit(0);
    } catch (error) {
        console.error(`${name}: FAILED: ${error instanceof Failure ? error.message : error.stack || error}`);
        const log = args?.out && path.join(args.out, 'serve.log');
        if (serveLog && log && fs.existsSync(log)) {
            const tail = fs.readFileSync(log, 'utf8').split('\n').slice(-15).join('\n');
            console.error(`--- the last lines of ${log}:\n${tail}`);
        }
        process.exit(1);
    }
}
