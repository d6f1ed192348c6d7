// Types of what scripts/pictures.mjs exports (for tests/browser/pictures.test.ts).
export function serve(out: string): Promise<{ url: string; close(): Promise<void> }>;
