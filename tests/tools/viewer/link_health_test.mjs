// SPDX-License-Identifier: MIT
// The live link's health (tools/viewer/web/link_health.js) from sequences and arrival times chosen here.
//   node link_health_test.mjs REPO_ROOT
import assert from 'node:assert/strict';
import path from 'node:path';

const { LinkHealth } = await import(path.join(process.argv[2], 'tools/viewer/web/link_health.js'));
const cases = {
  'a steady 50 Hz stream: rate 50, nothing dropped, age since the last frame': () => {
    const h = new LinkHealth(1000);
    for (let k = 0; k < 100; ++k) assert.equal(h.OnFrame(k + 1, 1000 + 20 * k), true);
    const s = h.State(2990);
    assert.equal(s.rate_hz, 50);
    assert.equal(s.age_ms, 10);
    assert.deepEqual([s.received, s.dropped, s.out_of_order], [100, 0, 0]);
  },
  'gaps count as dropped, late and repeated frames as out of order and are not drawn': () => {
    const h = new LinkHealth(1000);
    const drawn = [1, 2, 3, 6, 5, 6, 7, 10].map((seq, k) => h.OnFrame(seq, k));
    assert.deepEqual(drawn, [true, true, true, true, false, false, true, true]);
    const s = h.State(8);
    assert.deepEqual([s.received, s.dropped, s.out_of_order], [8, 4, 2]);
  },
  'a new connection may count from 1 again without being out of order; counters go on': () => {
    const h = new LinkHealth(1000);
    [5, 6, 7].forEach((seq, k) => h.OnFrame(seq, k));
    h.Reconnected();
    assert.equal(h.OnFrame(1, 10), true);
    assert.equal(h.OnFrame(3, 11), true);
    const s = h.State(12);
    assert.deepEqual([s.received, s.dropped, s.out_of_order], [5, 1, 0]);
  },
  'a silent link: rate falls to 0 and the age grows; nothing received yet: no age': () => {
    const h = new LinkHealth(1000);
    assert.equal(h.State(0).age_ms, null);
    h.OnFrame(1, 0);
    h.OnFrame(2, 100);
    assert.equal(h.State(500).rate_hz, 2);
    const s = h.State(5000);
    assert.equal(s.rate_hz, 0);
    assert.equal(s.age_ms, 4900);
  },
};
let passed = 0;
for (const [name, fn] of Object.entries(cases)) {
  try { fn(); passed += 1; console.log('PASS ' + name); } catch (e) { console.log(`FAIL ${name}: ${e.message}`); }
}
const n = Object.keys(cases).length;
console.log(`${passed} passed, ${n - passed} failed`);
process.exit(passed === n ? 0 : 1);
