#!/usr/bin/env node
// `npm start`: serves the app (vite's dev server, web/ with the shipped demo from public/)
// and prints its local URL. Runs after scripts/setup.mjs.
import { spawn } from 'node:child_process';
import { join } from 'node:path';
import { root } from './setup.mjs';

const port = process.env.PORT ?? '5173';
const vite = spawn(process.execPath, [join(root, 'node_modules', 'vite', 'bin', 'vite.js'), '--port', port, '--host', '127.0.0.1'], {
  cwd: root,
  stdio: 'inherit',
});
for (const signal of ['SIGINT', 'SIGTERM']) process.on(signal, () => vite.kill(signal));
vite.on('exit', (code) => process.exit(code ?? 0));
