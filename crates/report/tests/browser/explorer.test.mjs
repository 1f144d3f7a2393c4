// explorer.html in a real browser (Debian's Chromium driven by playwright-core): the page loads
// from disk without a console error, the θ slider changes the map, and the read-out at three
// named grid nodes equals `granclust predict` there to the printed digits; a screenshot of the
// page at θ = π goes into the report folder.
//
//   EXPLORER=results/report/explorer.html MODELS=results/models GRANCLUST_BIN=target/release/granclust \
//     node --test crates/report/tests/browser/
import { test } from "node:test";
import assert from "node:assert/strict";
import { spawnSync } from "node:child_process";
import path from "node:path";
import fs from "node:fs";
import { chromium } from "playwright-core";

const explorer = path.resolve(process.env.EXPLORER ?? "results/report/explorer.html");
const models = path.resolve(process.env.MODELS ?? path.join(path.dirname(explorer), "..", "models"));
const bin = process.env.GRANCLUST_BIN ?? "target/release/granclust";
const browser = process.env.CHROMIUM ?? "/usr/bin/chromium";

// Named grid nodes: N, A (mm), θ/π.
const POINTS = [
  [2976, 4.0, 1.0],
  [4500, 2.0, 1.0],
  [3167, 3.125, 0.75],
];

// The criteria of the shipped study, both estimators of each.
const CRITERIA = ["ks", "ks_frame", "caging", "caging_frame"];

function predict(n, a, t) {
  const out = spawnSync(bin, ["predict", "--particles", String(n), "--amplitude-mm", String(a),
    "--phase-pi", String(t), "--models", models], { encoding: "utf8" });
  assert.equal(out.status, 0, out.stderr);
  const grab = (crit, re) => {
    const line = out.stdout.split("\n").find((l) => l.trim().startsWith(crit + " "));
    assert.ok(line, `no ${crit} line in:\n${out.stdout}`);
    return line.match(re)[1];
  };
  const both = (crit) => ({
    value: grab(crit, /= ([+-]\d+\.\d+) \(/),
    p: grab(crit, /P\(cluster\) = (\d\.\d+)/),
  });
  return Object.fromEntries(CRITERIA.map((c) => [c, both(c)]));
}

test("explorer.html works in Chromium and reads out what predict prints", async () => {
  assert.ok(fs.existsSync(explorer), `no ${explorer}: run granclust study first`);
  const size = fs.statSync(explorer).size;
  assert.ok(size < 3e6, `explorer.html is ${size} bytes`);
  const b = await chromium.launch({
    executablePath: browser,
    headless: true,
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  try {
    const page = await b.newPage({ viewport: { width: 1280, height: 760 } });
    const errors = [];
    page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto("file://" + explorer);
    const canvas = () => page.$eval("#map", (c) => c.toDataURL());

    // The slider has ≥ 33 θ values and changes the map.
    const steps = await page.$eval("#theta", (s) => +s.max + 1);
    assert.ok(steps >= 33, `${steps} θ values`);
    const atPi = await canvas();
    await page.$eval("#theta", (s) => { s.value = "0"; s.dispatchEvent(new Event("input")); });
    assert.notEqual(await canvas(), atPi, "the map does not change with θ");
    assert.equal(await page.$eval("#theta-value", (e) => e.textContent), "0.0000");

    for (const [n, a, t] of POINTS) {
      const expected = predict(n, a, t);
      for (const crit of CRITERIA) {
        // The page lists every criterion of the bundle; pick this one by its id.
        const ci = await page.evaluate((id) => String(D.criteria.findIndex((c) => c.id === id)), crit);
        assert.notEqual(ci, "-1", `the page has no criterion ${crit}`);
        await page.selectOption("#criterion", ci);
        const where = await page.evaluate(([n, a, t]) => {
          const i = D.n.indexOf(n), j = D.a.indexOf(a), k = D.theta.indexOf(t);
          const s = document.getElementById("theta");
          s.value = String(k);
          s.dispatchEvent(new Event("input"));
          return { i, j, k, x: xOf(n), y: yOf(a) };
        }, [n, a, t]);
        assert.ok(where.i >= 0 && where.j >= 0 && where.k >= 0, `(${n}, ${a}, ${t}) is not a node`);
        const box = await (await page.$("#map")).boundingBox();
        await page.mouse.move(box.x + where.x, box.y + where.y);
        const text = await page.$eval("#readout", (e) => e.textContent);
        assert.match(text, new RegExp(`N = ${n} +A = ${a} mm +θ/π = ${t}`));
        assert.ok(text.includes(`= ${expected[crit].value} (`), `${crit} at ${n}, ${a}, ${t}: page\n${text}\npredict ${expected[crit].value}`);
        assert.ok(text.includes(`P(cluster) = ${expected[crit].p} (`), `${crit} P at ${n}, ${a}, ${t}: page\n${text}\npredict ${expected[crit].p}`);
        assert.match(text, /nearest run: N = \d+/);
        console.log(`${crit} at N = ${n}, A = ${a} mm, θ/π = ${t}: page and predict ${expected[crit].value}, P(cluster) ${expected[crit].p}`);
      }
    }

    // Back to θ = π, KS, for the screenshot beside the report.
    await page.selectOption("#criterion", "0");
    await page.$eval("#theta", (s) => { s.value = s.max; s.dispatchEvent(new Event("input")); });
    const box = await (await page.$("#map")).boundingBox();
    await page.mouse.move(box.x + box.width * 0.45, box.y + box.height * 0.5);
    const shot = path.join(path.dirname(explorer), "explorer-theta-pi.png");
    await page.screenshot({ path: shot, fullPage: true });
    console.log(`screenshot: ${shot}; page ${size} bytes`);
    assert.deepEqual(errors, [], "console errors");
  } finally {
    await b.close();
  }
});
