/**
 * The wire types the frontend declares by hand (types.ts, *Api.ts) checked against the types
 * generated from the backend's OpenAPI (schema.d.ts, `npm run gen:api`): `tsc` fails when the
 * backend's responses no longer fit what the frontend reads, or the frontend's requests no
 * longer fit what the backend accepts. Nothing here runs.
 */
import type { components } from "./schema";
import type * as campaigns from "./campaignsApi";
import type * as datasets from "./datasetsApi";
import type * as gold from "./goldApi";
import type * as phase1 from "./phase1Api";
import type * as queries from "./queriesApi";
import type * as refine from "./refineApi";
import type * as screenings from "./screeningsApi";
import type * as users from "./usersApi";
import type * as wire from "./types";

type S = components["schemas"];

/** What the server sends must fit what the client expects. */
type Reads<Server, Client> = [Server] extends [Client] ? true : ["server type does not fit", Server, Client];
/** What the client sends must fit what the server accepts. */
type Sends<Client, Server> = [Client] extends [Server] ? true : ["client type does not fit", Client, Server];

// eslint-disable-next-line @typescript-eslint/no-unnecessary-type-parameters -- the parameter is the check
function contract<T extends true>(): T | undefined {
  return undefined;
}

export const checks = [
  contract<Reads<S["UserOut"], wire.User>>(),
  contract<Reads<S["SessionOut"], wire.Session>>(),
  contract<Sends<wire.LoginRequest, S["LoginIn"]>>(),
  contract<Sends<wire.WorkerLinkRequest, S["WorkerLinkIn"]>>(),
  contract<Reads<S["DatasetOut"], wire.Dataset>>(),
  contract<Sends<wire.DatasetCreate, S["DatasetIn"]>>(),
  contract<Reads<S["VideoOut"], wire.Video>>(),
  contract<Reads<S["IngestOut"], wire.UploadResult>>(),
  contract<Reads<S["ObjectOut"], queries.VideoObject>>(),
  contract<Reads<S["MaskImportOut"], queries.MaskImportResult>>(),
  contract<Reads<S["QueryOut"], queries.QueryPoint>>(),
  contract<Sends<queries.SamplingParams, S["SamplingIn"]>>(),
  contract<Sends<queries.BoxSamplingParams, S["BoxSamplingIn"]>>(),
  contract<Sends<queries.NewQuery, S["QueryIn"]>>(),
  contract<Sends<queries.QueryPatch, S["QueryPatch"]>>(),
  contract<Reads<S["CampaignRef"], phase1.CampaignRef>>(),
  contract<Reads<S["EnterOut"], phase1.EnterResult>>(),
  contract<Reads<S["AssignmentOut"], phase1.Assignment>>(),
  contract<Sends<phase1.AnswerIn, S["AnswerIn"]>>(),
  contract<Reads<S["SaveOut"], phase1.SaveOut>>(),
  contract<Reads<S["SubmitOut"], phase1.SubmitOut>>(),
  contract<Reads<S["CampaignOut"], campaigns.Campaign>>(),
  contract<Reads<S["GoldVideoOut"], gold.GoldVideo>>(),
  contract<Reads<S["GoldImportOut"], gold.GoldImportResult>>(),
  contract<Reads<S["QualityOut"], gold.QualityReport>>(),
  contract<Reads<S["CampaignCreatedOut"], campaigns.CampaignCreated>>(),
  contract<Sends<campaigns.CampaignCreate, S["CampaignIn"]>>(),
  contract<Reads<S["ProgressOut"], campaigns.CampaignProgress>>(),
  contract<Reads<S["WorkerOut"], campaigns.CampaignWorker>>(),
  contract<Reads<S["AccountOut"], users.Account>>(),
  contract<Reads<S["AccountPageOut"], users.AccountPage>>(),
  contract<Sends<users.StaffCreate, S["StaffIn"]>>(),
  contract<Sends<users.AccountPatch, S["AccountPatch"]>>(),
  contract<Reads<S["DatasetStatsOut"], datasets.DatasetStats>>(),
  contract<Reads<S["RefineAssignmentOut"], refine.RefineAssignment>>(),
  contract<Sends<refine.RevisionSave, S["RevisionIn"]>>(),
  contract<Reads<S["SavedRevisionOut"], refine.SavedRevision>>(),
  contract<Sends<refine.AssistBody, S["AssistIn"]>>(),
  contract<Reads<S["AssistOut"], refine.AssistAnswer>>(),
  contract<Reads<S["RefineSubmitOut"], { revision_id: number; phase3_queued: boolean }>>(),
  contract<Reads<S["RefinerHomeOut"], refine.RefinerHome>>(),
  contract<Reads<S["QueueOut"], refine.RefineQueue>>(),
  contract<Reads<S["QueueDetailOut"], refine.QueueDetail>>(),
  contract<Sends<refine.QueueCreate, S["QueueIn"]>>(),
  contract<Sends<refine.EnqueueBody, S["EnqueueIn"]>>(),
  contract<Reads<S["VideoReviewOut"], refine.VideoReview>>(),
  contract<Reads<S["HistoryOut"], refine.TrackHistory>>(),
  contract<Reads<S["RevisionPointsOut"], refine.RevisionPoints>>(),
  contract<Reads<S["CompareOut"], refine.Comparison>>(),
  contract<Sends<refine.ReviewBody, S["ReviewIn"]>>(),
  contract<Reads<S["ReviewEventOut"], refine.ReviewEvent>>(),
  contract<Reads<S["ScreeningOut"], screenings.Screening>>(),
  contract<Sends<screenings.ScreeningCreate, S["ScreeningIn"]>>(),
  contract<Sends<{ action: screenings.ScreeningAction }, S["DecisionIn"]>>(),
];
