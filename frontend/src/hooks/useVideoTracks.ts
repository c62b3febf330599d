import { useQuery } from "@tanstack/react-query";
import { refineApi, type ReviewTrack } from "../api/refineApi";
import { drawnTrack, trackColour, type DrawnTrack } from "../canvas/trackDraw";

/**
 * A video's tracks as the admin sees them (the review page and the video page): every track
 * with its newest revision and the phase-1 spread, from one query.
 */
export function useVideoReview(videoId: number, enabled = true) {
  return useQuery({ queryKey: ["review", videoId], queryFn: () => refineApi.videoReview(videoId), enabled });
}

/** The tracks that have a revision (consensus, imported, refined): the ones there is to draw. */
export function tracksWithRevision(tracks: readonly ReviewTrack[]): ReviewTrack[] {
  return tracks.filter((t) => t.points !== null);
}

/** Drawing arrays of those tracks; the i-th gets the i-th colour on both pages. */
export function drawnReviewTracks(tracks: readonly ReviewTrack[]): DrawnTrack[] {
  return tracks.map((t, i) =>
    drawnTrack(t.track_id, trackColour(i), t.points ?? [], { spread: t.phase1_spread ?? null, answers: t.phase1_answers ?? null }),
  );
}
