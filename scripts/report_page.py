"""The report's page, in markdown (report.md) and HTML (index.html): the headline numbers
in a table, then each figure with what it shows, or why it is missing."""
import html
import os


def fmt(v, unit=""):
    if v is None:
        return "n/a"
    if isinstance(v, float):
        text = "%.3g" % v
    else:
        text = str(v)
    return text + ((" " + unit) if unit else "")


def headline_rows(s):
    """(figure, value) rows of the table from the summary dict."""
    rows = [("bag", os.path.basename(s["bag"])),
            ("duration", fmt(s.get("duration_s"), "s")),
            ("messages", fmt(sum(s.get("messages", {}).values())))]
    fr = s.get("frames") or {}
    if any(v is not None for v in fr.values()):
        rows.append(("board frames sent / decoded / dropped / samples lost",
                     " / ".join(fmt(fr.get(k)) for k in ("sent", "decoded", "dropped", "lost"))))

    def group(title, key, names, unit):
        d = s.get(key) or {}
        if any(d.get(n) is not None for n in names):
            rows.append((title + " (" + ", ".join(names) + ")",
                         " / ".join(fmt(d.get(n)) for n in names) + " " + unit))

    group("orientation RMSE vs truth, filtered", "orientation_rmse_deg",
          ["roll", "pitch", "yaw", "total"], "deg")
    group("orientation RMSE vs truth, raw accel/mag", "raw_orientation_rmse_deg",
          ["roll", "pitch", "yaw"], "deg")
    group("filtered - raw RMS (no truth)", "filtered_minus_raw_rms_deg", ["roll", "pitch", "yaw"], "deg")
    group("altitude RMSE", "altitude_rmse_m", ["baro", "gps", "fused"], "m")
    group("position RMSE (3-D)", "position_rmse_m", ["gps", "fused", "naive"], "m")
    group("velocity RMSE", "velocity_rmse_mps", ["fused", "naive"], "m/s")
    if s.get("outage_drift_m") is not None:
        rows.append(("fused drift at the end of the longest GPS outage",
                     "%s after %s" % (fmt(s["outage_drift_m"], "m"), fmt(s.get("outage_s"), "s"))))
    nd = s.get("naive_drift_m") or {}
    if nd:
        rows.append(("naive integration error after 10 / 30 / 60 s (vs %s)" % nd.get("reference"),
                     " / ".join(fmt(nd.get("after_%ds_m" % k)) for k in (10, 30, 60)) + " m"))
        rows.append(("naive integration: time to 10 m / 100 m of error",
                     " / ".join(fmt(nd.get("time_to_%dm_s" % k)) for k in (10, 100)) + " s"))
    for topic, r in sorted((s.get("rates_hz") or {}).items()):
        rows.append(("rate %s (mean, min over 1 s, max gap)" % topic,
                     "%s Hz, %s, %s" % (fmt(r.get("mean_hz")), fmt(r.get("min_hz_1s")),
                                        fmt(r.get("max_gap_s"), "s"))))
    dc = s.get("driver_counters") or {}
    for key in ("frames dropped", "samples lost", "checksum errors", "reconnects"):
        if key in dc:
            rows.append(("driver: " + key + " (last)", fmt(dc[key])))
    return rows


def write_pages(out_dir, summary, sections):
    """sections: [(title, caption, png or None, reason or None)]."""
    rows = headline_rows(summary)
    missing = summary.get("missing_topics") or []
    notes = summary.get("notes") or []

    md = ["# Flight report: %s" % os.path.basename(summary["bag"]), "",
          "Made by `scripts/report` from `%s`. Times are seconds from the first stamp; "
          "numbers in `summary.json`." % summary["bag"], "",
          "| figure | value |", "|---|---|"]
    md += ["| %s | %s |" % (a, b) for a, b in rows]
    md.append("")
    if missing:
        md += ["Not in the bag: " + "; ".join(missing) + ".", ""]
    for n in notes:
        md.append("- note: " + n)
    if notes:
        md.append("")
    for title, caption, png, reason in sections:
        md += ["## " + title, "", caption, ""]
        md += ["![%s](%s)" % (title, png) if png else "*Not drawn: %s.*" % reason, ""]
    with open(os.path.join(out_dir, "report.md"), "w") as f:
        f.write("\n".join(md))

    e = html.escape
    h = ["<!DOCTYPE html>", "<html><head><meta charset=\"utf-8\">",
         "<title>Flight report: %s</title>" % e(os.path.basename(summary["bag"])),
         "<style>body{font-family:sans-serif;max-width:1000px;margin:auto}"
         "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px}"
         "img{max-width:100%}.skip{color:#a00}</style></head><body>",
         "<h1>Flight report: %s</h1>" % e(os.path.basename(summary["bag"])),
         "<p>Made by <code>scripts/report</code> from <code>%s</code>. Times are seconds from "
         "the first stamp; numbers in <a href=\"summary.json\">summary.json</a>, the same page "
         "in <a href=\"report.md\">report.md</a>.</p>" % e(summary["bag"]),
         "<table><tr><th>figure</th><th>value</th></tr>"]
    h += ["<tr><td>%s</td><td>%s</td></tr>" % (e(a), e(b)) for a, b in rows]
    h.append("</table>")
    if missing:
        h.append("<p class=\"skip\">Not in the bag: %s.</p>" % e("; ".join(missing)))
    if notes:
        h.append("<ul>" + "".join("<li>note: %s</li>" % e(n) for n in notes) + "</ul>")
    for title, caption, png, reason in sections:
        h += ["<h2>%s</h2>" % e(title), "<p>%s</p>" % e(caption)]
        h.append("<img src=\"%s\" alt=\"%s\">" % (e(png), e(title)) if png else
                 "<p class=\"skip\">Not drawn: %s.</p>" % e(reason))
    h.append("</body></html>")
    with open(os.path.join(out_dir, "index.html"), "w") as f:
        f.write("\n".join(h) + "\n")
