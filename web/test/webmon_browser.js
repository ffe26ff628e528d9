// Browser test of drivebench-webmon (run by tests/integration/test_webmon.cpp):
// headless Debian Chromium driven by playwright-core.
//   node web/test/webmon_browser.js URL SCREENSHOT.png TARGET_RPM RAMP_RPM_S
// Opens the page, checks that the plots move and hold the telemetry received,
// sets the speed reference from the page (the scenario player ramps it in
// simulated time) and waits until the measured speed settles at it,
// changes a parameter (accepted, then refused with the reason), resets faults,
// saves a screenshot and ends the run (plant.end_run). Prints one "WINDOW <index> <speed_true_mean>" line per
// telemetry window the page received (the C++ test compares them with
// `drivebench topic echo <drive>/telemetry`) and exits non-zero on a failed check.
"use strict";
const { chromium } = require("playwright-core");

const [url, screenshot, targetArg, rampArg] = process.argv.slice(2);
const target = Number(targetArg || "900");
const ramp = Number(rampArg || "0");
const RPM = 60 / (2 * Math.PI);
const WAIT = 60000;  // ms: an upper bound for a loaded 2-core machine, not a timing requirement

function check(name, ok, detail) {
  console.log(`CHECK ${name}: ${ok ? "ok" : "FAIL"} ${detail || ""}`);
  if (!ok) throw new Error(`check '${name}' failed: ${detail || ""}`);
}

async function answerOf(page, id) {
  await page.waitForFunction((i) => { const t = document.getElementById(i).textContent; return t && !t.startsWith("waiting"); }, id, { timeout: WAIT });
  return page.evaluate((i) => ({ text: document.getElementById(i).textContent, ok: document.getElementById(i).classList.contains("ok") }), id);
}

(async () => {
  const browser = await chromium.launch({
    executablePath: "/usr/bin/chromium",
    headless: true,
    // Root in a container: Chromium's sandbox needs user namespaces it may not get.
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
  });
  let page;
  try {
    page = await browser.newPage({ viewport: { width: 1380, height: 900 } });
    const errors = [];
    page.on("pageerror", (e) => errors.push(String(e)));
    await page.goto(url);
    await page.waitForFunction(() => window.drivebench && window.drivebench.telemetry.length >= 3, null, { timeout: WAIT });

    // The plots move: the speed plot gets newer sim times.
    const t0 = await page.evaluate(() => { const d = window.drivebench.plots.speed.data[0]; return d[d.length - 1]; });
    await page.waitForFunction((t) => { const d = window.drivebench.plots.speed.data[0]; return d[d.length - 1] > t; }, t0, { timeout: WAIT });
    const t1 = await page.evaluate(() => { const d = window.drivebench.plots.speed.data[0]; return d[d.length - 1]; });
    check("plots move", t1 > t0, `sim time ${t0} -> ${t1}`);

    // What is plotted is what arrived: every point of the true-speed curve is the window's mean in rpm.
    const plotted = await page.evaluate((rpm) => {
      const db = window.drivebench, p = db.plots.speed, n = p.data[0].length, k = db.telemetry.length;
      let bad = 0;
      for (let i = 1; i <= Math.min(n, k); i++) {
        const t = db.telemetry[k - i];
        // A window without a plant sample has no true speed (NaN on the bus, null in JSON): a gap in the plot.
        const want = t.speed_true_mean === null ? null : t.speed_true_mean * rpm;
        if (p.data[0][n - i] !== t.sim_time || p.data[4][n - i] !== want) bad++;
      }
      return { bad, compared: Math.min(n, k) };
    }, RPM);
    check("plot holds the telemetry", plotted.bad === 0 && plotted.compared >= 3, JSON.stringify(plotted));

    // Speed reference from the page; the plant follows: the controller's reference in force reaches
    // the target and the measured (encoder) and true speeds settle within 2 % of it. A lockstep run
    // is never late, so this holds however slowly the loaded machine runs it; WAIT only bounds it.
    const v0 = await page.evaluate((rpm) => { const d = window.drivebench.telemetry; return d[d.length - 1].speed_measured_mean * rpm; }, RPM);
    await page.fill("#ref-rpm", String(target));
    await page.fill("#ref-ramp", String(ramp));
    await page.click("#ref-send");
    const ref = await answerOf(page, "ref-answer");
    check("speed reference accepted", ref.ok && ref.text.includes("accepted"), ref.text);
    // Settled, not passing through: every window of the last 0.1 s of simulated time is in the band.
    await page.waitForFunction(([want, rpm]) => {
      const d = window.drivebench.telemetry, last = d[d.length - 1], band = 0.02 * Math.abs(want);
      if (Math.abs(last.speed_reference_mean * rpm - want) >= 0.01) return false;
      let i = d.length - 1;
      for (; i >= 0 && d[i].sim_time >= last.sim_time - 0.1; i--)
        if (Math.abs(d[i].speed_measured_mean * rpm - want) >= band || Math.abs(d[i].speed_true_mean * rpm - want) >= band) return false;
      return i >= 0 && d.length - 1 - i >= 3;  // the windows reach back 0.1 s
    }, [target, RPM], { timeout: WAIT });
    const last = await page.evaluate(() => window.drivebench.telemetry[window.drivebench.telemetry.length - 1]);
    check("plant follows the reference", true, `from ${v0.toFixed(1)} rpm: reference in force ${(last.speed_reference_mean * RPM).toFixed(2)} rpm, ` +
          `measured ${(last.speed_measured_mean * RPM).toFixed(2)} rpm, true ${(last.speed_true_mean * RPM).toFixed(2)} rpm at sim time ${last.sim_time.toFixed(3)} s`);

    // A parameter change, accepted; an invalid one, refused with the reason.
    await page.fill("#param-target", "controller.kp");
    await page.fill("#param-value", "2");
    await page.click("#param-send");
    const kp = await answerOf(page, "param-answer");
    check("parameter accepted", kp.ok && kp.text.includes("accepted"), kp.text);
    await page.fill("#param-value", "-1");
    await page.click("#param-send");
    const bad = await answerOf(page, "param-answer");
    check("bad parameter refused with the reason", !bad.ok && bad.text.includes("refused") && bad.text.includes("kp"), bad.text);

    await page.click("#fault-reset");
    const reset = await answerOf(page, "fault-answer");
    check("fault reset answered", reset.ok && reset.text.includes("accepted"), reset.text);

    const health = await page.evaluate(() => Object.values(window.drivebench.status).map((s) => s.node + "=" + s.state).sort().join(","));
    check("component health shown", /controller=RUNNING/.test(health) && /plant=RUNNING/.test(health), health);
    check("no page errors", errors.length === 0, errors.join(" | "));

    await page.screenshot({ path: screenshot, fullPage: true });
    console.log("SCREENSHOT " + screenshot);
    const windows = await page.evaluate(() => window.drivebench.telemetry.map((t) => [t.window, t.speed_true_mean]));
    for (const [w, v] of windows) console.log(`WINDOW ${w} ${v}`);

    // The operator ends the run from the page (plant.end_run), through the webmon's participant: a
    // new DDS participant at this point (a CLI) sometimes crashed the bench on the loaded 2-core VM
    // (Fast DDS shared-memory "Interprocess mutex timeout" while allocating its port).
    await page.fill("#param-target", "plant.end_run");
    await page.fill("#param-value", "1");
    await page.click("#param-send");
    const end = await answerOf(page, "param-answer");
    check("run ended from the page", end.ok && end.text.includes("accepted"), end.text);
  } catch (e) {
    if (page) await page.screenshot({ path: screenshot, fullPage: true }).catch(() => {});
    console.log("ERROR " + e.message);
    process.exitCode = 1;
  } finally {
    await browser.close();
  }
})();
