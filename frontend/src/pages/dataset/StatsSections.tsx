import { useId, type ReactNode } from "react";
import { Link } from "react-router";
import type { DatasetStats, Displacement } from "../../api/datasetsApi";
import { BarChart } from "../../charts/BarChart";
import { stackSegments } from "../../charts/scale";
import { InfoTip } from "../../components/InfoTip";
import { DASH, int, num, pct } from "./statsFormat";

/** The sections of the statistics page; each figure's header carries the backend's definition. */

type Props = { stats: DatasetStats };

function Section({ title, table, children, className }: { title: string; table?: string; children: ReactNode; className?: string }) {
  const id = useId();
  return (
    <section className={`card stats-section ${className ?? ""}`} aria-labelledby={id}>
      <h2 id={id}>
        {title}
        {table && <span className="table-ref"> · {table}</span>}
      </h2>
      {children}
    </section>
  );
}

export function OverviewTable({ stats }: Props) {
  const o = stats.overall;
  const d = stats.definitions;
  const cols: { key: string; label: string; value: string; def?: string }[] = [
    { key: "num_tracks", label: "Tracks", value: int(o.num_tracks), def: d.num_tracks },
    { key: "static_share", label: "Static points", value: pct(o.static_share), def: d.static_share },
    { key: "reappearance_mean", label: "Reappearances", value: num(o.reappearance_mean, 2), def: d.reappearance_mean },
    { key: "objects_per_video", label: "Objects / video", value: num(o.objects_per_video), def: d.objects_per_video },
    { key: "mean_track_duration", label: "Track duration", value: num(o.mean_track_duration), def: d.mean_track_duration },
    { key: "num_videos", label: "Videos", value: int(o.num_videos) },
    { key: "occlusion_rate_mean", label: "Occlusion rate", value: pct(o.occlusion_rate_mean), def: d.occlusion_rate_mean },
    { key: "total_frames", label: "Total frames", value: int(o.total_frames) },
  ];
  return (
    <Section title="Overview" table="Table 1">
      <div className="table-scroll">
        <table className="stats-table" aria-label="Dataset statistics (Table 1)">
          <thead>
            <tr>
              <th scope="col">Dataset</th>
              {cols.map((c) => (
                <th key={c.key} scope="col" className="num">
                  <InfoTip text={c.def}>{c.label}</InfoTip>
                </th>
              ))}
            </tr>
          </thead>
          <tbody>
            <tr>
              <th scope="row">{stats.dataset.name}</th>
              {cols.map((c) => (
                <td key={c.key} className="num" data-stat={c.key}>
                  {c.value}
                </td>
              ))}
            </tr>
          </tbody>
        </table>
      </div>
      {o.objects_source && (
        <p className="muted small">Objects per video from {o.objects_source.replace(/_/g, " ").replace("+", " and ")}.</p>
      )}
    </Section>
  );
}

export function MotionSection({ stats }: Props) {
  const o = stats.overall;
  const bars = stats.motion_bucket_labels.map((label, i) => ({
    label,
    value: o.motion_buckets[label] ?? null,
    className: `bucket-${i}`,
  }));
  return (
    <Section title="Motion" table="Table 6" className="motion-section">
      <figure className="chart-figure">
        <BarChart
          title="Share of tracks per motion bucket (% of the 256×256 diagonal per frame)"
          bars={bars}
          format={(v) => pct(v)}
          tickFormat={(v) => `${num(v, 0)}%`}
          max={100}
        />
        <figcaption className="muted small">
          <InfoTip text={stats.definitions.motion_buckets}>Motion buckets</InfoTip>: mean frame-to-frame displacement as %
          of the 256×256 diagonal, the evaluation&apos;s motion partition.
        </figcaption>
      </figure>
      <table className="stats-table compact" aria-label="Motion breakdown (Table 6)">
        <thead>
          <tr>
            <th scope="col">Bucket</th>
            <th scope="col" className="num">
              Share of tracks
            </th>
            <th scope="col" className="num">
              Tracks
            </th>
          </tr>
        </thead>
        <tbody>
          {bars.map((b) => (
            <tr key={b.label} data-bucket={b.label}>
              <th scope="row" className="mono">
                {b.label}
              </th>
              <td className="num">{pct(b.value)}</td>
              <td className="num">{b.value === null ? DASH : int(Math.round((b.value * o.num_tracks) / 100))}</td>
            </tr>
          ))}
        </tbody>
      </table>
    </Section>
  );
}

const KIND_ORDER = ["gradient", "random", "background", "manual"];

export function KindsSection({ stats }: Props) {
  const kinds = stats.overall.tracks_per_kind;
  const names = [...KIND_ORDER.filter((k) => k in kinds), ...Object.keys(kinds).filter((k) => !KIND_ORDER.includes(k))];
  if (names.length === 0) return null;
  const bars = names.map((k) => ({ label: k, value: kinds[k] ?? 0 }));
  return (
    <Section title="Query kinds" className="kinds-section">
      <figure className="chart-figure">
        <BarChart title="Tracks per query kind" bars={bars} format={(v) => int(v)} integer width={360} height={240} />
        <figcaption className="muted small">
          The ITTO export writes one .npy per kind (<code>_gradient</code>, <code>_random</code>,{" "}
          <code>_background</code>); manual queries go with random.
        </figcaption>
      </figure>
    </Section>
  );
}

export function DisplacementSection({ stats }: Props) {
  const o = stats.overall;
  const rows: { key: "frame_to_start" | "frame_to_frame"; label: string; value: Displacement | null }[] = [
    { key: "frame_to_start", label: "Frame to start", value: o.frame_to_start },
    { key: "frame_to_frame", label: "Frame to frame", value: o.frame_to_frame },
  ];
  return (
    <Section title="Displacement" table="Table 7">
      <table className="stats-table" aria-label="Displacement (Table 7)">
        <thead>
          <tr>
            <th scope="col" rowSpan={2}>
              Displacement
            </th>
            <th scope="colgroup" colSpan={2}>
              Normalised (% of diagonal)
            </th>
            <th scope="colgroup" colSpan={2}>
              Pixels
            </th>
          </tr>
          <tr>
            <th scope="col" className="num">Mean</th>
            <th scope="col" className="num">Std</th>
            <th scope="col" className="num">Mean</th>
            <th scope="col" className="num">Std</th>
          </tr>
        </thead>
        <tbody>
          {rows.map((r) => (
            <tr key={r.key} data-row={r.key}>
              <th scope="row">
                <InfoTip text={stats.definitions[r.key]}>{r.label}</InfoTip>
              </th>
              <td className="num">{pct(r.value?.normalised_mean, 2)}</td>
              <td className="num">{pct(r.value?.normalised_std, 2)}</td>
              <td className="num">{num(r.value?.pixels_mean, 2)}</td>
              <td className="num">{num(r.value?.pixels_std, 2)}</td>
            </tr>
          ))}
        </tbody>
      </table>
    </Section>
  );
}

export function BorSection({ stats }: Props) {
  const { bor, objects_per_video: objects } = stats.overall;
  return (
    <Section title="Object complexity" table="Table 2">
      {bor ? (
        <table className="stats-table" aria-label="Object complexity (Table 2)">
          <thead>
            <tr>
              <th scope="col">Dataset</th>
              <th scope="col" className="num">
                <InfoTip text={stats.definitions.bor}>Video BOR mean</InfoTip>
              </th>
              <th scope="col" className="num">Video BOR std</th>
              <th scope="col" className="num">Object BOR mean</th>
              <th scope="col" className="num">Object BOR std</th>
              <th scope="col" className="num">
                <InfoTip text={stats.definitions.objects_per_video}>Objects / video</InfoTip>
              </th>
              <th scope="col" className="num">Videos with masks</th>
            </tr>
          </thead>
          <tbody>
            <tr>
              <th scope="row">{stats.dataset.name}</th>
              <td className="num" data-stat="bor_video_mean">{num(bor.video_mean, 2)}</td>
              <td className="num">{num(bor.video_std, 2)}</td>
              <td className="num" data-stat="bor_object_mean">{num(bor.object_mean, 2)}</td>
              <td className="num">{num(bor.object_std, 2)}</td>
              <td className="num">{num(objects, 2)}</td>
              <td className="num">{int(bor.videos)}</td>
            </tr>
          </tbody>
        </table>
      ) : (
        <p className="muted">
          No bounding-box occlusion rate: it comes from object masks, and no video of this dataset has masks with more
          than background. Import masks (a .zip of <code>&lt;frame&gt;.png</code>, pixel value = object id) on a video.
        </p>
      )}
    </Section>
  );
}

export function VideosTable({ stats }: Props) {
  const labels = stats.motion_bucket_labels;
  return (
    <Section title="Per video">
      <div className="table-scroll">
        <table className="stats-table" aria-label="Statistics per video">
          <thead>
            <tr>
              <th scope="col">Video</th>
              <th scope="col" className="num">Frames</th>
              <th scope="col" className="num">Size</th>
              <th scope="col" className="num">Tracks</th>
              <th scope="col" className="num">Skipped</th>
              <th scope="col" className="num">Static</th>
              <th scope="col" className="num">Occlusion</th>
              <th scope="col" className="num">Reapp.</th>
              <th scope="col">
                <InfoTip text="Share of the video's tracks per motion bucket, coloured as in the Motion chart.">
                  Motion buckets
                </InfoTip>
              </th>
              <th scope="col" className="num">Video BOR</th>
            </tr>
          </thead>
          <tbody>
            {stats.videos.map((v) => (
              <tr key={v.video_id} data-video={v.name}>
                <th scope="row">
                  <Link to={`/videos/${String(v.video_id)}`}>{v.name}</Link>
                </th>
                <td className="num">{int(v.num_frames)}</td>
                <td className="num">
                  {v.width}×{v.height}
                </td>
                <td className="num" data-stat="num_tracks">{int(v.stats.num_tracks)}</td>
                <td className="num">{int(v.skipped_tracks)}</td>
                <td className="num">{pct(v.stats.static_share)}</td>
                <td className="num">{pct(v.stats.occlusion_rate_mean)}</td>
                <td className="num">{num(v.stats.reappearance_mean, 2)}</td>
                <td>
                  <MotionStrip labels={labels} shares={v.stats.motion_buckets} />
                </td>
                <td className="num">{v.has_masks ? num(v.stats.bor?.video_mean, 2) : "no masks"}</td>
              </tr>
            ))}
          </tbody>
        </table>
      </div>
    </Section>
  );
}

/** One stacked bar of a video's motion-bucket shares (the same numbers as text for AT). */
function MotionStrip({ labels, shares }: { labels: string[]; shares: Record<string, number | null> }) {
  if (labels.every((l) => shares[l] == null)) return <span className="muted">{DASH}</span>;
  const text = labels.map((l) => `${l} ${pct(shares[l])}`).join(", ");
  const segments = stackSegments(labels.map((l) => shares[l] ?? 0));
  return (
    <svg className="motion-strip" viewBox="0 0 100 10" preserveAspectRatio="none" role="img" aria-label={text}>
      <title>{text}</title>
      {segments.map((seg, i) => (
        <rect key={labels[i]} x={seg.start} y={0} width={seg.size} height={10} className={`bucket-${i}`} />
      ))}
    </svg>
  );
}
