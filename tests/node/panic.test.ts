// A Rust panic in the wasm core reaches JavaScript as a RegradeError with code `panic` and
// the panic's own message (never a bare `unreachable` trap), and the next job works on a
// fresh instance.
import { describe, expect, it } from 'vitest';
import { debugPanic, inspect } from '../../web/solver/worker';
import { RegradeError } from '../../web/solver/errors';
import { publicFile, wasmBytes } from '../support/wasm';

describe('the panic boundary (wasm in node)', () => {
  it('reports a panic with its message and recovers for the next job', async () => {
    const before = await inspect(publicFile('characters/girl.glb'), wasmBytes());
    const error = await debugPanic('boundary test: index out of range', wasmBytes()).catch((e) => e);
    expect(error).toBeInstanceOf(RegradeError);
    expect(error.code).toBe('panic');
    expect(error.message).toContain('boundary test: index out of range');
    expect(error.message).not.toMatch(/^unreachable/);
    const after = await inspect(publicFile('characters/girl.glb'), wasmBytes());
    expect(after.meshes[0].triangles).toBe(before.meshes[0].triangles);
  });
});
