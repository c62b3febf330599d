import { Link, useParams } from "react-router";
import type { Accuracy, PhaseQuality, QualityReport, QualityScope } from "../../api/goldApi";
import { useQuality } from "../../api/goldQueries";
import { BarChart } from "../../charts/BarChart";
import { ErrorNotice } from "../../components/ErrorNotice";
import { Spinner } from "../../components/Spinner";
import { GoldNav } from "./GoldNav";
import { binLabels, fmt } from "./qualityFormat";

/** `/campaigns/:campaignId/quality` and `/datasets/:datasetId/quality` — accuracy on gold. */
export function QualityPage({ scope }: { scope: QualityScope }) {
  const params = useParams();
  const id = (scope === "campaigns" ? params.campaignId : params.datasetId) ?? "";
  const report = useQuality(scope, id);
  if (report.isPending) return <Spinner label="Loading the gold report" />;
  if (report.isError) return <ErrorNotice error={report.error} />;
  return <QualityView report={report.data} scope={scope} />;
}

function QualityView({ report: r, scope }: { report: QualityReport; scope: QualityScope }) {
  const back = scope === "campaigns" ? `/campaigns/${String(r.scope.id)}` : "/gold";
  return (
    <div className="quality-page">
      {scope === "datasets" && <GoldNav />}
      <nav className="breadcrumb" aria-label="Breadcrumb">
        <Link to={scope === "campaigns" ? "/campaigns" : "/gold"}>{scope === "campaigns" ? "Campaigns" : "Gold"}</Link>{" "}
        <span aria-hidden="true">/</span> <Link to={back}>{r.scope.name}</Link> <span aria-hidden="true">/</span>
      </nav>
      <div className="page-head">
        <div>
          <h1>Gold quality: {r.scope.name}</h1>
          <p className="muted">
            {r.gold_tracks} gold tracks. Errors in the gold videos&apos; pixels; within δ over frames where the ground truth is
            visible; mean, median and p90 over frames both call visible.
          </p>
        </div>
      </div>

      <section className="card c-section" aria-labelledby="paper-title">
        <h2 id="paper-title">Phase 1 vs phase 2</h2>
        <table className="c-table" aria-labelledby="paper-title">
          <thead>
            <tr>
              <th scope="col" />
              <th scope="col" className="num">Within 2 px</th>
              <th scope="col" className="num">Mean error</th>
              <th scope="col" className="num">Paper: within 2 px</th>
              <th scope="col" className="num">Paper: mean error</th>
            </tr>
          </thead>
          <tbody>
            {r.paper_table.map((row) => (
              <tr key={row.phase}>
                <th scope="row">{row.name}</th>
                <td className="num">{fmt(row.within_2, 1, " %")}</td>
                <td className="num">{fmt(row.mean_error, 2, " px")}</td>
                <td className="num">{fmt(row.paper_within_2, 2, " %")}</td>
                <td className="num">{fmt(row.paper_mean_error, 2, " px")}</td>
              </tr>
            ))}
          </tbody>
        </table>
        <p className="muted small">
          The paper&apos;s figures are its Kubric validation (§3); TAP-Vid&apos;s pipeline: {r.tapvid_within_2} % within 2 px.
        </p>
      </section>

      <FigureTable
        title="Per phase (what the pipeline produced)"
        id="phases-title"
        first="Phase"
        extra="Tracks"
        rows={r.phases.map((p) => ({ key: String(p.phase), name: p.name, extra: p.tracks, accuracy: p.accuracy }))}
        thresholds={r.thresholds}
      />
      {r.phases.map((p) => (
        <PhasePlots key={p.phase} phase={p} edges={r.histogram_edges} />
      ))}
      <FigureTable
        title="Per annotator (their own work)"
        id="annotators-title"
        first="Annotator"
        extra="Segments / tracks"
        rows={r.annotators.map((a) => ({
          key: `${String(a.user_id)}-${String(a.phase)}`,
          name: `${a.name} · phase ${String(a.phase)}`,
          extra: a.units,
          accuracy: a.accuracy,
        }))}
        thresholds={r.thresholds}
      />
      <FigureTable
        title="Per gold video"
        id="videos-title"
        first="Video"
        extra="Tracks"
        rows={r.videos.map((v) => ({
          key: `${String(v.video_id)}-${String(v.phase)}`,
          name: `${v.name} · phase ${String(v.phase)}`,
          extra: v.tracks,
          accuracy: v.accuracy,
        }))}
        thresholds={r.thresholds}
      />
      <FigureTable
        title="Overall (every annotator's work)"
        id="overall-title"
        first=""
        extra="Annotators"
        rows={[{ key: "all", name: "All", extra: r.annotators.length, accuracy: r.overall }]}
        thresholds={r.thresholds}
      />
    </div>
  );
}

interface FigureRow {
  key: string;
  name: string;
  extra: number;
  accuracy: Accuracy;
}

function FigureTable({
  title,
  id,
  first,
  extra,
  rows,
  thresholds,
}: {
  title: string;
  id: string;
  first: string;
  extra: string;
  rows: FigureRow[];
  thresholds: number[];
}) {
  return (
    <section className="card c-section" aria-labelledby={id}>
      <h2 id={id}>{title}</h2>
      {rows.length === 0 ? (
        <p className="muted">Nothing labelled on gold yet.</p>
      ) : (
        <div className="table-scroll">
          <table className="c-table" aria-labelledby={id}>
            <thead>
              <tr>
                <th scope="col">{first}</th>
                <th scope="col" className="num">{extra}</th>
                {thresholds.map((d) => (
                  <th key={d} scope="col" className="num">
                    &lt; {d} px
                  </th>
                ))}
                <th scope="col" className="num">Mean</th>
                <th scope="col" className="num">Median</th>
                <th scope="col" className="num">p90</th>
                <th scope="col" className="num">Visibility</th>
                <th scope="col" className="num">False hidden</th>
                <th scope="col" className="num">False visible</th>
                <th scope="col" className="num">Frames (visible / both)</th>
              </tr>
            </thead>
            <tbody>
              {rows.map((row) => {
                const a = row.accuracy;
                return (
                  <tr key={row.key}>
                    <th scope="row">{row.name}</th>
                    <td className="num">{row.extra}</td>
                    {thresholds.map((d) => (
                      <td key={d} className="num">
                        {fmt(a.within[String(d)] ?? null, 1, " %")}
                      </td>
                    ))}
                    <td className="num">{fmt(a.mean_error, 2, " px")}</td>
                    <td className="num">{fmt(a.median_error, 2, " px")}</td>
                    <td className="num">{fmt(a.p90_error, 2, " px")}</td>
                    <td className="num">{fmt(a.visibility_accuracy, 1, " %")}</td>
                    <td className="num">{fmt(a.false_hidden_rate, 1, " %")}</td>
                    <td className="num">{fmt(a.false_visible_rate, 1, " %")}</td>
                    <td className="num">
                      {a.gt_visible} / {a.both_visible}
                    </td>
                  </tr>
                );
              })}
            </tbody>
          </table>
        </div>
      )}
    </section>
  );
}

function PhasePlots({ phase: p, edges }: { phase: PhaseQuality; edges: (number | null)[] }) {
  const total = p.histogram.reduce((s, n) => s + n, 0);
  const labels = binLabels(edges);
  const hist = p.histogram.map((n, i) => ({ label: labels[i] ?? String(i), value: total ? (100 * n) / total : null }));
  const byOffset = p.error_by_offset.map((row) => ({ label: String(row.offset), value: row.mean_error }));
  return (
    <section className="card c-section" aria-labelledby={`plots-${String(p.phase)}`}>
      <h2 id={`plots-${String(p.phase)}`}>{p.name}: errors</h2>
      <div className="quality-plots">
        <figure>
          <BarChart title={`${p.name}: share of frames per error (px)`} bars={hist} format={(v) => `${v.toFixed(0)}%`} max={100} />
          <figcaption className="muted small">Error histogram (px), share of frames both call visible</figcaption>
        </figure>
        <figure>
          <BarChart title={`${p.name}: mean error by frames from the query frame`} bars={byOffset} format={(v) => v.toFixed(1)} />
          <figcaption className="muted small">Mean error (px) by distance in frames from the query frame</figcaption>
        </figure>
      </div>
    </section>
  );
}
